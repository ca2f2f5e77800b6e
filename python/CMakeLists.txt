# The Python module: holocast/_holocast (pybind11) beside holocast/__init__.py, laid out as a
# package in ${PROJECT_BINARY_DIR}/python (PYTHONPATH=build/python) and installed into
# HOLOCAST_PYTHON_INSTALL_DIR (under the install prefix unless absolute).
pybind11_add_module(_holocast MODULE NO_EXTRAS src/module.cpp src/options.cpp src/stream.cpp)
target_link_libraries(_holocast PRIVATE holocast_cli)
set_target_properties(_holocast PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/holocast
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

set(HOLOCAST_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f ${HOLOCAST_PYTHON_FILES})
  configure_file(holocast/${f} ${PROJECT_BINARY_DIR}/python/holocast/${f} COPYONLY)
endforeach()

set(HOLOCAST_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the holocast package (relative: under the prefix)")
install(TARGETS _holocast LIBRARY DESTINATION ${HOLOCAST_PYTHON_INSTALL_DIR}/holocast)
list(TRANSFORM HOLOCAST_PYTHON_FILES PREPEND holocast/)
install(FILES ${HOLOCAST_PYTHON_FILES} DESTINATION ${HOLOCAST_PYTHON_INSTALL_DIR}/holocast)
