"""Motion planning for the cyborg swarm (the paper's "motion planning" block).

- :mod:`tgi_planner.tgi`: the TGI rule (free motion and move-toward-crowd), all followers of a
  round decided together (``TGIFollowers``), and its cohesion extensions. Start here.
- :mod:`tgi_planner.conventional`: the go-to-goal planner with stall recovery, for the leader and
  for every cyborg under individual control (a baseline of the comparisons).
- :mod:`tgi_planner.boids`: the BOIDS baseline.
- :mod:`tgi_planner.neighbourhood`: what a follower senses within its sensing range.
- :mod:`tgi_planner.plan`: the planners' common output.
- :mod:`tgi_planner.factory`: planners from parameter values, as the nodes and the headless graph
  build them.
- :mod:`tgi_planner.nodes`: the rclpy nodes over these (the only module importing rclpy).
"""
