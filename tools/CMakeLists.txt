# tools/: the rooms that wire the modules together, bottom to top (docs/architecture.md):
#   io -> dataset -> eval -> config -> simulate -> pipeline -> gnss_quality, batch -> tune -> cli
# Each folder is one library target; cli/ holds the `gvo` binary and one file per command.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)

# The version and source folder that outputs name and defaults read (GVO_VERSION,
# GVO_SOURCE_DIR); the rooms that use them link it privately.
add_library(gvo_build_info INTERFACE)
target_compile_definitions(gvo_build_info INTERFACE
  GVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GVO_VERSION="${GVO_VERSION_STRING}")
if(GVO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(io)
add_subdirectory(dataset)
add_subdirectory(eval)
add_subdirectory(config)
add_subdirectory(simulate)
add_subdirectory(pipeline)
add_subdirectory(gnss_quality)
add_subdirectory(image_quality)
add_subdirectory(batch)
add_subdirectory(tune)
add_subdirectory(cli)
add_subdirectory(studies)
if(GVO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
