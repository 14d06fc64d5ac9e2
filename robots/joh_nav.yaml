# Joh exploring and navigating: the network of `abba experiment rendezvous`
# (ABBA paper section 4.3, spec section 7). While exploring (`not Planning`) Joh drives
# Forward toward the least-known direction, avoiding obstacles on its bump sensor; every
# Forward run from one location to another leaves an instance `Forward@A>B` (added at
# run time by navigation.Navigator), and SOM-neighbouring locations are joined both ways.
# FloSeen (the Flo tracker) is what starts a labelling; a rendezvous request then sets a
# goal on Joh's own location FD with the shared label.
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
conditions: [Navigating, Planning, FloSeen]
modules:
  - name: Forward
    preconditions: [not Planning]
    track: []
