# endoswarm::sim — the Box2D world, sensors, actuators, the run loop, metrics,
# traces and sweep statistics. Box2D types never leave its source files.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB sim_scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.json)
add_library(endoswarm_sim STATIC ${sim_sources})
add_library(endoswarm::sim ALIAS endoswarm_sim)
target_include_directories(endoswarm_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(endoswarm_sim
  PUBLIC endoswarm::controller nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE box2d::box2d endoswarm::options)
endoswarm_embed(endoswarm_sim NAMESPACE endoswarm::sim::data FILES ${sim_scenarios})
endoswarm_build_speed(endoswarm_sim PCH <nlohmann/json.hpp> <box2d/box2d.h> <vector> <string>)
endoswarm_hot_code(endoswarm_sim)
