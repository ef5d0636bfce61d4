# SIMULATION ONLY: speed of one simulated step (render + encode + detect).
add_executable(bm_sim_step bm_sim_step.cpp)
target_link_libraries(bm_sim_step PRIVATE divnav_options divnav_sim benchmark::benchmark)
