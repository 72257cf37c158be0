# libpng for PNG files (sensors/common/png_io.h says why not OpenCV's imgcodecs)
find_package(PNG REQUIRED)
# Boost.Math (headers only) for Student's t (common/statistics.h)
find_package(Boost 1.74 REQUIRED)
gvo_add_library(gvo_common
  SOURCES common/atomic_file.cc common/cleanup.cc common/lie.cc common/output_lock.cc common/png_io.cc common/rng.cc common/statistics.cc common/validation.cc
  DEPS Eigen3::Eigen PNG::PNG Boost::headers)

# gnss/: the types (time, frames, ephemerides, observations), models/ (the published
# atmosphere, range and wind-up models the estimators share), rinex/ (reading and writing),
# emulator/ (the receiver emulator: constellation, error processes, occlusion, its stages)
gvo_add_library(gvo_gnss
  SOURCES
    gnss/gps_time.cc gnss/wgs84.cc gnss/observation.cc gnss/ephemeris.cc
    gnss/models/ionosphere.cc gnss/models/troposphere.cc gnss/models/range_model.cc gnss/models/phase_windup.cc
    gnss/rinex/rinex_fields.cc gnss/rinex/rinex_obs.cc gnss/rinex/rinex_nav.cc gnss/rinex/rinex_writer.cc
    gnss/emulator/emulator.cc gnss/emulator/constellation.cc gnss/emulator/error_process.cc
    gnss/emulator/atmosphere_truth.cc gnss/emulator/occlusion.cc gnss/emulator/receiver_profile.cc
    gnss/emulator/channels.cc gnss/emulator/satellite_truth.cc gnss/emulator/propagation.cc
    gnss/emulator/multipath.cc gnss/emulator/signal.cc gnss/emulator/tracking.cc
  DEPS gvo_common Eigen3::Eigen)

# camera/: the offscreen GL context, the MuJoCo stereo renderer and the
# stereo calibration. The GL platform library (OSMesa or EGL) is dlopen()ed.
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_path(EGL_INCLUDE_DIR EGL/egl.h REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
gvo_add_library(gvo_camera
  SOURCES camera/gl_context.cc camera/stereo_renderer.cc camera/stereo_calib.cc camera/image_effects.cc
          camera/camera_profile.cc
  DEPS gvo_common Eigen3::Eigen ${MUJOCO_LIBRARY} ${OpenCV_LIBS} ${CMAKE_DL_LIBS})
target_include_directories(gvo_camera SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS} ${EGL_INCLUDE_DIR})
