# io/: the line-level readers every room reads its files with (CSV fields and
# numbers, the strict YAML map).
gvo_add_library(gvo_io
  SOURCES csv.cc yaml_util.cc
  DEPS gvo_gnss gvo_common yaml-cpp)
