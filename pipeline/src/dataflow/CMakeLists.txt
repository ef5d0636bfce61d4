# divnav_dataflow: in-process topics (pooled messages passed by pointer, lock-free mailboxes), the
# Stage interface, its runners (one thread per stage at a fixed rate; lockstep for simulation)
# and the message types. No DDS here: stages/ bridges these topics to DDS.
divnav_library(divnav_dataflow
  SOURCES stage.cpp stage_thread.cpp lockstep_executor.cpp messages.cpp
  PUBLIC_DEPS divnav_core divnav_runtime divnav_map divnav_nav divnav_language Eigen3::Eigen
  PRIVATE_DEPS spdlog::spdlog)
