# Flo's sweep-and-dump network: ABBA paper (seed 001), section 3.2, Figures 8 and 9.
#
# Flo Follows walls (sweeping litter along them) until a fixed period (Timer) expires,
# then DumpLitter drives away from the wall and leaves what the brush carries as a pile;
# ReverseTurn turns back until a wall is on the left; Stop is a hard-wired reflex on
# FrontHit. The top-level goal is Cleaning. Derived links (abba inspect robots/flo.yaml):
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
conditions: [ObstacleOnLeft, Timer, FrontHit, Cleaning]
modules:
  - name: Follow
    preconditions: [ObstacleOnLeft, not Timer]
    correlations: {Timer: 0.8}
  - name: DumpLitter
    preconditions: [Timer]
    correlations: {Timer: -0.9, ObstacleOnLeft: -0.8, Cleaning: 0.9}
  - name: ReverseTurn
    preconditions: [not ObstacleOnLeft]
    correlations: {ObstacleOnLeft: 0.8}
  - name: Stop
    preconditions: [FrontHit]
    reflex: FrontHit
goals:
  - {condition: Cleaning, kind: permanent}
