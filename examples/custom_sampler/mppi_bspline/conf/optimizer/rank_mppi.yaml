# RankMPPI: MPPI weighted by the samples' cost rank (mppi_bspline.RankMPPI)
_target_: mppi_bspline.RankMPPI
params:
  temperature: 0.1
