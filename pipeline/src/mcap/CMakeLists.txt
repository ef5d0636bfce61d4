# divnav_mcap: the MCAP file format (record and replay): the project's own writer and reader,
# written from the specification (no C++ MCAP library is packaged for Debian 12). zstd and lz4
# chunk compression from Debian's libzstd / liblz4, CRC-32 from zlib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
divnav_library(divnav_mcap
  SOURCES mcap_records.cpp mcap_writer.cpp mcap_reader.cpp
  PUBLIC_DEPS divnav_core
  PRIVATE_DEPS PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB spdlog::spdlog)
