# endoswarm::controller — the neural-endocrine core. Links only Eigen and
# nlohmann-json: no Box2D, no SQLite, no HTTP.
add_subdirectory(core)
file(GLOB controller_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(endoswarm_controller STATIC ${controller_sources})
add_library(endoswarm::controller ALIAS endoswarm_controller)
target_include_directories(endoswarm_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(endoswarm_controller
  PUBLIC endoswarm::core nlohmann_json::nlohmann_json
  PRIVATE Eigen3::Eigen endoswarm::options)
endoswarm_embed(endoswarm_controller NAMESPACE endoswarm::controller::data
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/params/default.json)
endoswarm_build_speed(endoswarm_controller PCH <nlohmann/json.hpp> <Eigen/Core> <vector> <string>)
endoswarm_hot_code(endoswarm_controller)
