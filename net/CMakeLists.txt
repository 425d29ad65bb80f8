# lantern_net: wire format and validation, clock sync, the ENet transport and its thread
# (later: security, discovery, election). Depends on nothing of ours and on no platform
# library: no Vulkan, no SDL (DESIGN §2), so a thin peer and the tests build it anywhere.
# ENet and libsodium are linked PRIVATE: only Transport.cpp includes <enet/enet.h>, only
# Cpace.cpp and SecureChannel.cpp include <sodium.h>.
file(GLOB LANTERN_NET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lantern_net STATIC ${LANTERN_NET_SOURCES})
lantern_warnings(lantern_net)
target_include_directories(lantern_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(lantern_net PRIVATE PkgConfig::ENET PkgConfig::SODIUM PUBLIC Threads::Threads)
