# fit_model --batch docs/comparison --out docs/fit_validation --jobs 1, at ebfd6b040a06: only what the records determine (fit.md says why)
arena_sim:
  ros__parameters:
    model:
      # fitted: 0.5404 to 0.6996 (95 %), 205 events; default 0.5
      contact_stop_probability: 0.6207194237101845
      # fitted: 0.4195 to 0.7825 (95 %), 462 events; default 0.5
      neighbour_rest_gain: 0.5729144620253386
      # fitted: 9.652 to 12.36 (95 %), 499 events; default 10
      rest_bout_mean: 10.923326577667355
      # fitted: 1.649 to 3.247 (95 %), 31 events; default 3
      shelter_rest_factor: 2.3140334056327427
      # fitted: 0.2891 to 0.3152 (95 %), 133 events; default 0.3
      turn_noise: 0.3014732674941851
      # fitted: 0.821 to 1.103 (95 %), 133 events; default 1
      turn_tau: 0.9515541129290989
      # fitted: 14.53 to 19.63 (95 %), 232 events; default 20
      walk_bout_mean: 16.88652171838811
      # fitted: 0.02611 to 0.03262 (95 %), 107 events; default 0.03
      walk_speed_median: 0.029231225450716655
      # fitted: 0.2768 to 0.4129 (95 %), 107 events; default 0.35
      walk_speed_sigma: 0.3483938323067849
