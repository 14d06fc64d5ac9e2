# Flo exploring and navigating: the network the navigation experiments run
# (`abba experiment planning|contingency|shortcut|odometry|rendezvous`), ABBA paper
# section 4 and spec section 7.
#
# While exploring (`not Planning`), Flo drives Forward across open floor toward the
# least-known direction, and every `explore_open_s` seconds (Timer) Follows a wall for a
# spell (FindWall finds one first). Stop and ReverseTurn are the reflexes of flo.yaml.
# Every CM that takes Flo from one location to another leaves an instance behind
# (`Forward@A>B`, `Follow@A>C`, added at run time by navigation.Navigator) whose
# preconditions are its start location and `Navigating`. With a goal on a location FD,
# Planning turns true at once (while some instance leads on from where Flo is) and the
# exploring CMs and reflexes stand down; Navigating turns true once the goal's pull has
# spread back to an instance leaving here (NavConfig.settle_on_pull; at the latest after
# `plan_settle_s`), and spreading activation over the instances is the plan. The
# instance it selects runs with spreading held until it stops (commit_to_instance).
# In a place no instance leaves, Planning is false and Flo explores its way out.
#
# gamma/phi = 14 (flo.yaml: 3.5): goal-oriented. With phi = 20, gamma = 70 the
# situation input of the location just left pulls Flo back to it (ping-pong between two
# locations): in session 2, lab seed 1 reached 2 of 20 goals that way, 16 of 20 with
# these values (before NavConfig.replan_on_arrival, which now also prevents it).
params:
  pi: 20
  theta: 45
  phi: 10
  gamma: 140
  delta: 50
  confidence_threshold: 0.5
  correlation_threshold: 0.5
  prior_strength: 4
  dt: 0.05
  refractory_s: 1.0
conditions: [ObstacleOnLeft, Timer, FrontHit, FrontBlocked, Navigating, Planning, Corner, DoorGap, Pole]
modules:
  - name: Forward
    preconditions: [not Timer, not Planning]
    track: []
  - name: Follow
    preconditions: [ObstacleOnLeft, Timer, not Planning]
    track: []
  - name: FindWall
    preconditions: [not ObstacleOnLeft, Timer, not FrontBlocked, not Planning]
    correlations: {ObstacleOnLeft: 0.7}
    track: [ObstacleOnLeft]
  - name: Stop
    preconditions: [FrontHit, not Planning]
    reflex: FrontHit
    track: []
  - name: ReverseTurn
    preconditions: [FrontBlocked, not Planning]
    reflex: FrontBlocked
    correlations: {ObstacleOnLeft: 0.8}
    track: [ObstacleOnLeft]
