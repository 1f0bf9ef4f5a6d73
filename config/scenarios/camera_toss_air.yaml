# Issue #11: the trunk camera sees a ball tossed from in front (releases.toss); drag on,
# compensated; re-planning on every new estimate.
ball: {sensor: camera, release: toss}
air: {enabled: true}
