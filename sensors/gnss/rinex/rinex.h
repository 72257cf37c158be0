// RINEX observation and navigation files: readers and writers.
//
// An umbrella header; each part has its own module and contract:
//   sensors/gnss/rinex/rinex_obs.h     observation reader (RINEX 2.xx and 3.00-3.05)
//   sensors/gnss/rinex/rinex_nav.h     navigation reader (RINEX 2.xx GPS, 3.00-3.05 GPS/Galileo)
//   sensors/gnss/rinex/rinex_writer.h  RINEX 3.03 observation and navigation writers
// (sensors/gnss/rinex/rinex_fields.h holds the field parsing the readers share.)
#pragma once

#include "sensors/gnss/rinex/rinex_nav.h"
#include "sensors/gnss/rinex/rinex_obs.h"
#include "sensors/gnss/rinex/rinex_writer.h"
