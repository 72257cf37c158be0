# config/: scenario files (one key per concern, defaults in the modules' options structs).
gvo_add_library(gvo_config
  SOURCES scenario.cc scenario_gnss.cc method.cc
  DEPS gvo_eval gvo_io gvo_sim gvo_camera gvo_gnss gvo_common)
target_link_libraries(gvo_config PRIVATE gvo_build_info)
