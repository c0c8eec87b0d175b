# ROS 1 message packages generated at build time by Debian's genmsg / gencpp / genpy, without
# catkin: the .msg files are staged under <build>/ros_msgs/share/<package>/msg, gencpp writes the
# C++ headers to <build>/ros_msgs/include/<package>/<Msg>.h and genpy the Python module to
# <python dir>/<python package>/msg (what `rostopic echo` imports). The generators are the ones
# catkin's generate_messages() runs, so the MD5 sums, definitions and serialisation are exactly a
# catkin build's.
#
# polygmap_find_message_generators() sets POLYGMAP_ROS_MSGGEN_WHY to "" when the generators are
# usable (else why not); polygmap_generate_messages() adds one package's generation commands.

function(polygmap_find_message_generators)
  set(why "")
  # A pyenv python3 first on PATH has no genmsg (DEPENDENCIES.md): Debian's interpreter.
  find_program(POLYGMAP_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_file(POLYGMAP_GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
  find_path(POLYGMAP_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
  find_file(POLYGMAP_GENPY_SCRIPT genmsg_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
  find_path(POLYGMAP_STD_MSGS_DIR Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
  if(NOT POLYGMAP_ROS_PYTHON)
    set(why "/usr/bin/python3 not found")
  elseif(NOT POLYGMAP_GENCPP_SCRIPT OR NOT POLYGMAP_GENCPP_TEMPLATES OR NOT POLYGMAP_GENPY_SCRIPT OR NOT POLYGMAP_STD_MSGS_DIR)
    set(why "message generators not found (python3-gencpp, python3-genpy, ros-std-msgs)")
  else()
    execute_process(COMMAND ${POLYGMAP_ROS_PYTHON} -c "import genmsg, gencpp, genpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT rc EQUAL 0)
      set(why "${POLYGMAP_ROS_PYTHON} cannot import genmsg, gencpp, genpy")
    endif()
  endif()
  set(POLYGMAP_ROS_MSGGEN_WHY "${why}" PARENT_SCOPE)
endfunction()

# polygmap_generate_messages(PACKAGE <C++ package> MSGS <.msg files>
#                            [PYTHON_PACKAGE <name> PYTHON_DIR <dir>] [MANIFEST <package.xml>]
#                            OUTPUTS <variable>)
# PACKAGE names the C++ namespace, the include folder and the message type; the .msg files may
# come from several source folders (they are staged into one). With PYTHON_DIR, genpy writes the
# module of PYTHON_PACKAGE (default PACKAGE). MANIFEST is staged beside msg/ so that rospack
# finds the package. Appends the generated files to <variable>.
function(polygmap_generate_messages)
  cmake_parse_arguments(G "" "PACKAGE;PYTHON_PACKAGE;PYTHON_DIR;MANIFEST;OUTPUTS" "MSGS" ${ARGN})
  set(share ${CMAKE_BINARY_DIR}/ros_msgs/share/${G_PACKAGE})
  set(inc ${CMAKE_BINARY_DIR}/ros_msgs/include/${G_PACKAGE})
  if(NOT G_PYTHON_PACKAGE)
    set(G_PYTHON_PACKAGE ${G_PACKAGE})
  endif()
  # Staged at configure time (configure_file re-runs CMake when a source changes).
  set(staged)
  foreach(src ${G_MSGS})
    get_filename_component(name ${src} NAME)
    configure_file(${src} ${share}/msg/${name} COPYONLY)
    list(APPEND staged ${share}/msg/${name})
  endforeach()
  if(G_MANIFEST)
    configure_file(${G_MANIFEST} ${share}/package.xml COPYONLY)
  endif()
  set(search -I${G_PACKAGE}:${share}/msg -Istd_msgs:${POLYGMAP_STD_MSGS_DIR})
  set(outputs)
  set(py_modules)
  foreach(msg ${staged})
    get_filename_component(name ${msg} NAME_WE)
    # A message's header holds its nested types' MD5 sums: it depends on every file of the package.
    add_custom_command(OUTPUT ${inc}/${name}.h
                       COMMAND ${POLYGMAP_ROS_PYTHON} ${POLYGMAP_GENCPP_SCRIPT} ${msg} -p ${G_PACKAGE} -o ${inc}
                               -e ${POLYGMAP_GENCPP_TEMPLATES} ${search}
                       DEPENDS ${staged} ${POLYGMAP_GENCPP_SCRIPT}
                       COMMENT "gencpp ${G_PACKAGE}/${name}" VERBATIM)
    list(APPEND outputs ${inc}/${name}.h)
    if(G_PYTHON_DIR)
      set(pymsg ${G_PYTHON_DIR}/${G_PYTHON_PACKAGE}/msg)
      add_custom_command(OUTPUT ${pymsg}/_${name}.py
                         COMMAND ${POLYGMAP_ROS_PYTHON} ${POLYGMAP_GENPY_SCRIPT} ${msg} -p ${G_PYTHON_PACKAGE} -o ${pymsg}
                                 -I${G_PYTHON_PACKAGE}:${share}/msg -Istd_msgs:${POLYGMAP_STD_MSGS_DIR}
                         DEPENDS ${staged} ${POLYGMAP_GENPY_SCRIPT}
                         COMMENT "genpy ${G_PYTHON_PACKAGE}/${name} -> ${G_PYTHON_DIR}" VERBATIM)
      list(APPEND py_modules ${pymsg}/_${name}.py)
    endif()
  endforeach()
  if(G_PYTHON_DIR)
    set(pkg ${G_PYTHON_DIR}/${G_PYTHON_PACKAGE})
    add_custom_command(OUTPUT ${pkg}/msg/__init__.py ${pkg}/__init__.py
                       COMMAND ${POLYGMAP_ROS_PYTHON} ${POLYGMAP_GENPY_SCRIPT} --initpy -p ${G_PYTHON_PACKAGE} -o ${pkg}/msg
                       COMMAND ${CMAKE_COMMAND} -E touch ${pkg}/__init__.py
                       DEPENDS ${py_modules}
                       COMMENT "genpy ${G_PYTHON_PACKAGE} module index -> ${G_PYTHON_DIR}" VERBATIM)
    list(APPEND outputs ${py_modules} ${pkg}/msg/__init__.py ${pkg}/__init__.py)
  endif()
  set(${G_OUTPUTS} ${${G_OUTPUTS}} ${outputs} PARENT_SCOPE)
endfunction()
