# The Python package: build/python/roverloop/ holds the compiled part (_core) next to the
# package's Python files; setup.sh puts build/python on Debian's python3 path with a .pth file.
pybind11_add_module(roverloop_python MODULE module.cc)
set_target_properties(roverloop_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/roverloop)
target_link_libraries(roverloop_python PRIVATE roverloop::episode_io roverloop::sim)
roverloop_options(roverloop_python)
foreach(f __init__.py __init__.pyi py.typed)
  configure_file(roverloop/${f} ${CMAKE_BINARY_DIR}/python/roverloop/${f} COPYONLY)
endforeach()
