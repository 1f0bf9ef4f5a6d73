# Issue #11: the trunk camera sees a ball dropped by a hand (position, time and velocity
# random); drag on, compensated; re-planning on every new estimate.
ball: {sensor: camera, release: hand}
air: {enabled: true}
