# Issue #11: motion capture sees the ball held by the releaser; the release time is not told.
# Drag on in the simulation, compensated by the planner; re-planning on every new estimate.
ball: {sensor: mocap, release: releaser}
air: {enabled: true}
