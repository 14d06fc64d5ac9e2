# Flo's sweep-and-dump network: ABBA paper (seed 001), section 3.2, Figures 8 and 9,
# with what Flo needs in the lab to get round corners and obstacles.
#
# Flo Follows walls (sweeping litter along them) until a fixed period (Timer) expires,
# then DumpLitter turns away from the wall and leaves what the brush carries as a pile;
# the goal is Cleaning (true just after a pile was dumped). Stop is a hard-wired reflex
# on FrontHit; ReverseTurn, a reflex on FrontBlocked (latched by a front hit until
# ReverseTurn has turned clear), backs off and turns right so the obstacle ends up on the
# left: "repeated reversing and turning or stopping". FindWall curves left when there
# is no wall on the left while sweeping (outer corners, after a dump). Corner, DoorGap and Pole are
# landmark FDs from the whiskers; their correlations are learned.
#
# Derived links (abba inspect robots/flo.yaml) include the paper's:
#   Follow -> DumpLitter (Timer) and DumpLitter -> Follow (not Timer): they feed each
#   other forward through the Timer; ReverseTurn -> Follow (ObstacleOnLeft): ReverseTurn
#   is a predecessor of Follow; Follow inhibits DumpLitter through ObstacleOnLeft
#   (DumpLitter drives away from the wall Follow needs).
params:
  pi: 20
  theta: 45
  phi: 20
  gamma: 70
  delta: 50
  confidence_threshold: 0.5
  correlation_threshold: 0.5
  prior_strength: 4
  dt: 0.01
  refractory_s: 1.0
conditions: [ObstacleOnLeft, Timer, FrontHit, FrontBlocked, Cleaning, Corner, DoorGap, Pole]
#
# Each CM learns against the conditions its behaviour can change (`track`); the reflex
# conditions are left to the CMs that deal with them, so a behaviour pre-empted by a
# front hit does not learn to "cause" it. That DumpLitter achieves Cleaning is designed
# in (`fixed`): it is the goal's only way into the network.
modules:
  - name: Follow
    preconditions: [ObstacleOnLeft, not Timer]
    correlations: {Timer: 0.8}
    track: [ObstacleOnLeft, Timer, Corner, DoorGap, Pole]
  - name: DumpLitter
    preconditions: [Timer]
    correlations: {Timer: -0.9, ObstacleOnLeft: -0.8, Cleaning: 0.9}
    fixed: [Cleaning]
    track: [ObstacleOnLeft, Timer]
  - name: Stop
    preconditions: [FrontHit]
    reflex: FrontHit
    track: []
  - name: ReverseTurn
    preconditions: [FrontBlocked]
    reflex: FrontBlocked
    correlations: {ObstacleOnLeft: 0.8}
    track: [ObstacleOnLeft, FrontHit, FrontBlocked, Corner]
  - name: FindWall
    preconditions: [not ObstacleOnLeft, not FrontBlocked, not Timer]
    correlations: {ObstacleOnLeft: 0.7}
    track: [ObstacleOnLeft, Corner, DoorGap, Pole]
goals:
  - {condition: Cleaning, kind: permanent}
