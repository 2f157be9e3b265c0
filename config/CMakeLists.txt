# The parameter machinery (field lists, ranges, checks): headers only, no dependencies, used by
# nav/ and sim/ alike.
add_library(roverloop_config INTERFACE)
add_library(roverloop::config ALIAS roverloop_config)
target_include_directories(roverloop_config INTERFACE ${PROJECT_SOURCE_DIR})
