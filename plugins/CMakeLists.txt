# Plugins: the interface a controller plugin is written against (plugin.h, installed) and the
# loader that dlopens them. Only this folder calls dlopen.
configure_file(plugin_abi.h.in ${PROJECT_BINARY_DIR}/generated/plugins/plugin_abi.h @ONLY)
find_package(Threads REQUIRED)
trackbench_library(trackbench_plugins plugins loader.cpp guard.cpp)
target_include_directories(trackbench_plugins PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(trackbench_plugins PUBLIC trackbench_controllers PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
install(FILES ${PROJECT_BINARY_DIR}/generated/plugins/plugin_abi.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/trackbench/plugins)
