# estimator/: SPP, Doppler and TDCP odometry (VO later). Never depends on sim/.
find_package(Ceres REQUIRED)
gvo_add_library(gvo_estimator
  SOURCES observables.cc spp.cc factors.cc chain_solver.cc tdcp_odometry.cc baselines.cc wnoa_interpolation.cc
  DEPS gvo_gnss gvo_common Ceres::ceres)
