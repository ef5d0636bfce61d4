# MCAP files checked against Foxglove's own implementation (@mcap/core in test/node, installed by
# deploy/setup.sh): what divnav writes, Foxglove reads (indexed and streamed); what Foxglove
# writes, divnav reads. Skipped, saying why, without Node.js or the npm packages.
divnav_test(test_mcap_interop
  SOURCES mcap_interop_test.cpp
  DEPS divnav_mcap nlohmann_json::nlohmann_json
  LABELS integration)
