# vla_serve: the HTTP + WebSocket server of `vla serve` — REST API, openpi-compatible policy
# WebSocket (msgpack), camera stream, metrics, and the web UI embedded from web/.
# Outside libraries, Debian packages installed by scripts/setup:
#   libboost-dev (Boost.Beast/Asio, header-only), libmsgpack-cxx-dev (msgpack-c++, header-only).
# Compile time: Beast lives in http_server.cpp and websocket_session.cpp only; msgpack in
# msgpack_numpy.cpp and policy_protocol.cpp. Torch-free.
find_package(Boost 1.74 REQUIRED)
# msgpack-c++ is header-only; its CMake package name changed across versions, the header not.
find_path(MSGPACK_INCLUDE_DIR msgpack.hpp REQUIRED)

# The web UI, embedded: regenerated whenever a file in web/ changes.
set(web_dir ${PROJECT_SOURCE_DIR}/web)
file(GLOB web_files CONFIGURE_DEPENDS RELATIVE ${web_dir}
     ${web_dir}/*.html ${web_dir}/*.js ${web_dir}/*.css ${web_dir}/*.svg)
list(SORT web_files)
list(TRANSFORM web_files PREPEND ${web_dir}/ OUTPUT_VARIABLE web_paths)
set(web_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cpp)
add_custom_command(
  OUTPUT ${web_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${web_cpp} -DROOT=${web_dir} "-DFILES=${web_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web_assets.cmake
  DEPENDS ${web_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web_assets.cmake
  COMMENT "Embedding the web UI (${web_dir})"
  VERBATIM)

file(GLOB serve_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_serve STATIC ${serve_sources} ${web_cpp})
target_include_directories(vla_serve SYSTEM PUBLIC ${MSGPACK_INCLUDE_DIR})
target_link_libraries(vla_serve
  PUBLIC vla_runtime vla_core Boost::headers Threads::Threads
  PRIVATE vla_warnings)
# Without it msgpack-c++ pulls Boost's optional/variant/fusion adaptors into every msgpack TU.
target_compile_definitions(vla_serve PUBLIC MSGPACK_NO_BOOST)
