# A deliberately degraded estimator for the gate's tests (docs/scale_out.md): the antenna lever
# arm with the wrong sign on its forward component (the scenarios' vehicle has it at
# [0.6, 0, 0.52]). The estimator still puts the antenna on the phases, so the antenna drift does
# not see it; the vehicle drift (the same segments at the vehicle origin) does.
lever_arm_m: [-0.6, 0.0, 0.52]
