# The seven volunteers as repeats of one test: crashlab validate --batch builds, per channel,
# the mean +- 1 SD corridor (sample SD) of the seven curves on a common grid
# (crashlab/validation/corridor.py).
name: nbdl_15g
method: mean_sd
sd_factor: 1
