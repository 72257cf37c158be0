# estimator/: SPP, Doppler and TDCP odometry and stereo VO. Never depends on sim/.
find_package(Ceres REQUIRED)
gvo_add_library(gvo_estimator
  SOURCES observables.cc spp.cc factors.cc stereo_factors.cc chain_solver.cc tdcp_odometry.cc baselines.cc wnoa_interpolation.cc vo_frames.cc
          tdcp/measurements.cc tdcp/screening.cc tdcp/window.cc tdcp/filter.cc
  DEPS gvo_gnss gvo_common Ceres::ceres)

# Stereo visual odometry (OpenCV front end, Ceres bundle adjustment).
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)
gvo_add_library(gvo_vo
  SOURCES stereo_frontend.cc stereo_vo.cc
  DEPS gvo_estimator ${OpenCV_LIBS})
target_include_directories(gvo_vo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
