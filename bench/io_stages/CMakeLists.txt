# Latency of the sim / perception / language stages through the stage interface (lockstep): one
# simulated step (sim + encode + detect), decompose and validate (rules, simulated validator, and
# the LVLM path against the scripted local HTTP server of the language tests).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BM_IO_HTTPLIB IMPORTED_TARGET cpp-httplib)
if(BM_IO_HTTPLIB_FOUND)
  add_executable(bm_io_stages bm_io_stages.cpp)
  target_include_directories(bm_io_stages PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/language)
  target_link_libraries(bm_io_stages PRIVATE divnav_options divnav_sim_stages PkgConfig::BM_IO_HTTPLIB
    spdlog::spdlog benchmark::benchmark)
endif()
