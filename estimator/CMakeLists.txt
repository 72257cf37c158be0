# estimator/: SPP, Doppler and TDCP odometry and stereo VO. Never depends on sim/.
# gnss/ (the L1 observables, SPP and the Doppler baseline), graph/ (factors, the chain
# solver, WNOA interpolation), tdcp/ (the TDCP filter), vo/ (the stereo front end and VO);
# at the top, the estimators' outputs (trajectory.h, vo_frames).
find_package(Ceres REQUIRED)
gvo_add_library(gvo_estimator
  SOURCES gnss/observables.cc gnss/spp.cc gnss/baselines.cc
          graph/factors.cc graph/stereo_factors.cc graph/chain_solver.cc graph/wnoa_interpolation.cc
          tdcp/tdcp_odometry.cc tdcp/measurements.cc tdcp/screening.cc tdcp/window.cc tdcp/filter.cc
          vo_frames.cc
  DEPS gvo_gnss gvo_common Ceres::ceres)

# Stereo visual odometry (OpenCV front end, Ceres bundle adjustment).
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)
gvo_add_library(gvo_vo
  SOURCES vo/stereo_frontend.cc vo/stereo_vo.cc
  DEPS gvo_estimator ${OpenCV_LIBS})
target_include_directories(gvo_vo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
