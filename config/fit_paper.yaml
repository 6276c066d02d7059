# The declared calibration of the insect model on the paper's own figures (#38 item 4), committed
# before any fit runs and not to be changed after one has: what the fit may move, what it aims at,
# what it must predict without having seen it, and when its profile is accepted. The sourced
# default (config/arena_sim.yaml) stays as it is; a fit writes a second profile beside it.
profile: config/arena_sim_paper_fit.yaml   # model.* values the fit found; the rest the default's

# What the fit may move: the assumptions (kind "assumption" in config/model_space.yaml) that the
# Morris screening (docs/sensitivity/morris.json) ranks among the five largest mu* for any target
# below, within their model_space ranges. Sourced values stay at their sources.
parameters:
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
  - what: time an overturned cyborg takes to right itself alone (the paper, Fig. 5b)
    model_test: recovery_alone_s       # measured on the engine: an overturned insect, no neighbour
    value: 26.5
    tolerance: 8.0
  - what: time an overturned cyborg takes with a neighbour grasped (the paper, Fig. 5b)
    model_test: recovery_aided_s
    value: 4.5
    tolerance: 2.0
  - what: radius of curvature of an evoked turn, 1 to 2.5 V (Erickson et al. 2015, about 10 to 25 cm)
    model_test: turn_radius_m          # insect_measures on simulated single-insect pulses
    value: 0.175
    tolerance: 0.075

# What it must predict without having been fitted to it: each a finding of the paper.
held_out:
  - what: entanglements TGI / BOIDS, markers under 6 cm (Fig. 4a, 4d)
    comparison_row: "entanglements, markers under 6 cm for a second (Fig. 4d): TGI / BOIDS"
    finding: ratio under 0.15
  - what: entanglements TGI / BOIDS, bodies overlapping (Fig. 4a, 4b)
    comparison_row: "entanglements, bodies overlapping for a second (Fig. 4b): TGI / BOIDS"
    finding: ratio under 0.15
  - what: share of a TGI trial the closest pair is under 6 cm (Fig. 4e)
    algorithm: tgi
    metric: closest_pair_close_share
    finding: under 0.5
  - what: the swarm gathered in the goal area (10 of 10 trials)
    algorithm: tgi
    metric: gathered_fraction
    finding: 1.0
  - what: stimulated share per follower, TGI / individual control (about 0.5)
    comparison_row: "stimulated share of the trial per follower: TGI / individual control"
    finding: ratio between 0.35 and 0.65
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
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
