# Joh's watch-and-vacuum network: ABBA paper (seed 001), section 2.2 and the experiment
# that opens section 2 (the dump hand-off), in the form of Flo's network (robots/flo.yaml).
#
# Joh keeps Flo in view (TrackFlo; Wander turns and roams until Flo is seen). When Flo
# announces a dump by radio while Joh sees it, Joh works out where the pile lies
# (PileReported), goes there (GoToPile) until it is near (NearPile), looks for litter
# about the reported place (SearchLitter) until it sees it (LitterSeen), servos onto it,
# driving over it since the vacuum is under Joh (ServoLitter), until it is on the pile
# (OnPile), and Vacuums it; the goal is Clean (true just after a pile was vacuumed).
# Joh drives on (Wander heading for where Flo should be, or hopping; GoToPile; a far
# ServoLitter) along the free corridor of the camera's free-space grid nearest its goal;
# it is Blocked when none near its way is free, and AvoidObstacle then turns until one
# is and drives along it, except near a pile (piles lie close to walls and furniture).
# ServoLitter too waits while Blocked: a pile seen from afar with a book in the way
# (bumped once, so the corridors through it are closed) is gone round, not stared at.
# TrackFlo does not need the way ahead: it turns on the spot to keep Flo in view and
# closes in only over free floor. BackOff is a reflex on Bumped (latched by the
# bump sensor until BackOff has backed away): the bump fires when Joh servos onto an
# obstacle that looked like litter, such as a book.
#
# Derived links (abba inspect robots/joh.yaml) include the chain the goal feeds back:
#   Vacuum <- ServoLitter (OnPile) <- SearchLitter (LitterSeen) <- GoToPile (NearPile),
# and Wander -> TrackFlo (FloSeen).
params:
  pi: 20
  theta: 15
  phi: 20
  gamma: 70
  delta: 50
  confidence_threshold: 0.5
  correlation_threshold: 0.5
  prior_strength: 4
  dt: 0.01
  refractory_s: 1.0
conditions: [Blocked, FloSeen, Bumped, PileReported, NearPile, LitterSeen, OnPile, Clean]
#
# As in Flo's network, each CM learns only against what its behaviour can change (`track`);
# that Vacuum achieves Clean is designed in (`fixed`): the goal's only way into the network.
modules:
  - name: BackOff
    preconditions: [Bumped]
    reflex: Bumped
    correlations: {Blocked: -0.6}
    track: [Blocked]
  - name: AvoidObstacle
    preconditions: [Blocked, not NearPile]
    correlations: {Blocked: -0.8}
    track: [Blocked]
  - name: Wander
    preconditions: [not FloSeen, not PileReported, not Blocked]
    correlations: {FloSeen: 0.6}
    track: [FloSeen]
  - name: TrackFlo
    preconditions: [FloSeen, not PileReported]
    correlations: {FloSeen: 0.7}
    track: [FloSeen]
  - name: GoToPile
    preconditions: [PileReported, not NearPile, not Blocked]
    correlations: {NearPile: 0.8}
    track: [NearPile]
  - name: SearchLitter
    preconditions: [NearPile, not LitterSeen, not OnPile]
    correlations: {LitterSeen: 0.8}
    track: [LitterSeen]
  - name: ServoLitter
    preconditions: [LitterSeen, not OnPile, not Blocked]
    correlations: {OnPile: 0.8}
    track: [OnPile]
  - name: Vacuum
    preconditions: [OnPile]
    correlations: {Clean: 0.9}
    fixed: [Clean]
    track: []
goals:
  - {condition: Clean, kind: permanent}
