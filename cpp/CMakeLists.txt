# splinecast.hpp: a header-only C++17 layer (RAII handles, exceptions with
# the library's message, spans over planes) over libsplinecast; installed
# beside the C headers, built and run by the install test
# (docs/examples/host_threads.cpp).
if(SPLINECAST_INSTALL)
  install(FILES splinecast.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
