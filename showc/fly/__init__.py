"""Flying a plan: timed references, the switched controller, its gains, the integrator.

Modules, in import order (each imports only from those above it):

``settings``    ReferenceSettings, SimSettings: the simulator's options (frozen records)
``profiles``    a transition's time-scaling s(t): quintic or minimum-jerk NLP, rate bounds
``references``  one profile per moving segment of a plan, its timing findings, r_i(t)
``gains``       communication graph, Riccati design, closed-loop margin, ``resolve_gains``
``control``     the control law: consensus, pinning, avoidance, lateral term, saturation
``stepper``     Verlet neighbour lists, barrier-aware sub-steps, exact integration
``findings``    barrier crossings, sub-step cap hits, misses at landing
``disturbances`` the real world's records: Wind, Noise, Links, Observer, Actuators, Faults
``wind``, ``noise``, ``links``, ``observer``, ``faults``: each model's state and its step
``spares``      dark parked drones taking over failed drones' slots
``disturbed``   ``DisturbedStepper``: the sampled controller flying on measurements, in the
                real world, on a switching circulant graph; what it measures of itself
``trial``       ``Trial``: what a disturbed flight measured of itself
``simulate``    ``simulate(plan, ...) -> Flight`` on the export / step time grid
``paper``       ``simulate_consensus``: the design paper's leaderless setting

Import from the modules (``from showc.fly.simulate import simulate``); this package
re-exports nothing, so ``showc.fly.simulate`` is always the module.
"""
