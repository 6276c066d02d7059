# The declared calibration of the insect model on the paper's own figures (#38 item 4), committed
# before any fit runs and not to be changed after one has: what the fit may move, what it aims at,
# what it must predict without having seen it, and when its profile is accepted. The sourced
# default (config/arena_sim.yaml) stays as it is; a fit writes a second profile beside it.
profile: config/arena_sim_paper_fit.yaml   # model.* values the fit found; the rest the default's

# What the fit may move: the assumptions (kind "assumption" in config/model_space.yaml) that the
# Morris screening (docs/sensitivity/morris.json) ranks among the five largest mu* for any target
# below, within their model_space ranges. Sourced values stay at their sources.
parameters:
  screening: docs/sensitivity/morris.json
  rule: top_mu_star
  per_target: 5
  kinds: [assumption]

# The figures it aims at, each a metric of a batch on the paper arena (10 seeds, 300 s), with the
# tolerance that counts as matching it.
targets:
  - what: TGI followers' degree of autonomy (the paper, Fig. 3e)
    algorithm: tgi
    metric: autonomy_followers
    value: 0.50
    tolerance: 0.05
# Not targets, though the issue suggested them: the recovery times of Fig. 5b (26.5 s alone, 4.5 s
# aided) and Erickson et al.'s turn radius are what sourced values of the model are taken from
# (recovery_self_mean, recovery_aided_mean; the turn's angle and run distance, pinned to the
# source by src/arena_sim/test/test_arena_engine.py), and this fit moves assumptions only, so
# they would add a constant to the discrepancy. (Amended before any fit ran.)

# What it must predict without having been fitted to it: each a finding of the paper, and the
# condition on the profile's figure under which it holds ("<" and ">=" a value, or "between" two).
held_out:
  - what: entanglements TGI / BOIDS, markers under 6 cm (Fig. 4a, 4d)
    comparison_row: "entanglements, markers under 6 cm for a second (Fig. 4d): TGI / BOIDS"
    finding: ratio under 0.15
    holds: ["<", 0.15]
  - what: entanglements TGI / BOIDS, bodies overlapping (Fig. 4a, 4b)
    comparison_row: "entanglements, bodies overlapping for a second (Fig. 4b): TGI / BOIDS"
    finding: ratio under 0.15
    holds: ["<", 0.15]
  - what: share of a TGI trial the closest pair is under 6 cm (Fig. 4e)
    algorithm: tgi
    metric: closest_pair_close_share
    finding: under 0.5
    holds: ["<", 0.5]
  - what: the swarm gathered in the goal area (10 of 10 trials)
    algorithm: tgi
    metric: gathered_fraction
    finding: 1.0
    holds: [">=", 1.0]
  - what: stimulated share per follower, TGI / individual control (about 0.5)
    comparison_row: "stimulated share of the trial per follower: TGI / individual control"
    finding: ratio between 0.35 and 0.65
    holds: ["between", 0.35, 0.65]
  - what: every shipped and generated arena (docs/shipped_arenas, docs/arenas)
    results: [shipped_arenas, arenas]
    finding: the comparison's direction as on the paper arena

# When the fitted profile is accepted: every target within its tolerance (mean over the batch),
# and then each held-out finding is reported as it comes out, reproduced or not; none is fitted
# again. The tracker is then calibrated for the profile as for the default, on the leader alone.
acceptance: every target within its tolerance
method:
  # optuna (TPE) minimising the sum over targets of (miss / tolerance)^2 on common seeds: it
  # needs no likelihood and few evaluations (each a batch), and installs from PyPI as a wheel;
  # before the paper, it must recover known values from a simulated "paper" (a profile chosen
  # inside the ranges, its own figures taken as the targets).
  sampler: optuna_tpe
  trials: 60
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]   # the comparison's; a follower's autonomy spreads 0.11 over them
  arena: paper
  duration: 300.0   # s per trial at most, as in the comparison
# The simulated "paper" the method must first recover: the profile at this share of each chosen
# parameter's range (0 its low end, 1 its high end), its own batch figures taken as the targets
# with the tolerances above. Fewer evaluations than the fit: it checks the method, not the model.
simulated:
  at: 0.3
  trials: 30
