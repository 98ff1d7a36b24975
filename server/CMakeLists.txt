# server/: endoswarm::store (SQLite: migrations, rows), endoswarm::service
# (queue, worker pool, REST and WebSocket on Boost.Beast) and the `endoswarm` CLI.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cli/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/endoswarm/version.hpp @ONLY)

file(GLOB store_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/store/*.cpp)
file(GLOB service_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp)
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
file(GLOB migration_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/migrations/*.sql)

if(store_sources)
  add_library(endoswarm_store STATIC ${store_sources})
  add_library(endoswarm::store ALIAS endoswarm_store)
  # The store knows rows, not simulation types: of the rest of the tree it sees
  # only the shared headers (endoswarm::core, for its embedded migrations).
  target_include_directories(endoswarm_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(endoswarm_store
    PUBLIC SQLite::SQLite3 nlohmann_json::nlohmann_json
    PRIVATE endoswarm::core endoswarm::options)
  endoswarm_embed(endoswarm_store NAMESPACE endoswarm::store::data FILES ${migration_files})
  endoswarm_build_speed(endoswarm_store PCH <nlohmann/json.hpp> <sqlite3.h> <vector> <string>)
endif()

# What the service and the CLI precompile: Beast/Asio, nlohmann-json, spdlog.
set(endoswarm_server_pch <boost/beast/core.hpp> <boost/beast/http.hpp> <boost/beast/websocket.hpp>
    <boost/asio.hpp> <nlohmann/json.hpp> <spdlog/spdlog.h> <vector> <string> <map> <memory>)

if(service_sources)
  add_library(endoswarm_service STATIC ${service_sources})
  add_library(endoswarm::service ALIAS endoswarm_service)
  target_include_directories(endoswarm_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                             PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  # prometheus-cpp's core only (registry, metric types, text serializer): GET
  # /metrics is served by the service's own HTTP server, not prometheus-cpp's pull.
  target_link_libraries(endoswarm_service
    PUBLIC endoswarm::store endoswarm::sim Boost::headers spdlog::spdlog Threads::Threads
    PRIVATE endoswarm::options prometheus-cpp::core)
  endoswarm_embed(endoswarm_service NAMESPACE endoswarm::service::data
    FILES ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi.json)
  endoswarm_build_speed(endoswarm_service PCH ${endoswarm_server_pch})
endif()

list(FILTER cli_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(endoswarm_cli STATIC ${cli_sources})
target_include_directories(endoswarm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(endoswarm_cli PUBLIC endoswarm::sim CLI11::CLI11 spdlog::spdlog
                                     PRIVATE endoswarm::options)
if(TARGET endoswarm_service)
  target_link_libraries(endoswarm_cli PUBLIC endoswarm::service)
endif()

endoswarm_build_speed(endoswarm_cli PCH <CLI/CLI.hpp> ${endoswarm_server_pch})

add_executable(endoswarm ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
target_link_libraries(endoswarm PRIVATE endoswarm_cli endoswarm::options)
set_target_properties(endoswarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
