# Debian's ROS 1 (scripts/setup.sh): roscpp through its pkg-config file, the std/geometry/sensor
# message headers, and genmsg/gencpp to generate crtk_msgs at build time. Sets FRAS_HAVE_ROS when
# all are found and FRAS_WITH_ROS is on; the ros module and its tests are built only then.
set(FRAS_HAVE_ROS OFF)
if(FRAS_WITH_ROS)
  pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp std_msgs geometry_msgs sensor_msgs)
  # gencpp's generator runs on Debian's python3 (the one with python3-genmsg), not whichever
  # python3 comes first on PATH.
  find_program(FRAS_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_file(FRAS_GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
  find_path(FRAS_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
  find_path(FRAS_STD_MSGS_DIR Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
  if(FRAS_ROS_PYTHON)
    execute_process(COMMAND ${FRAS_ROS_PYTHON} -c "import genmsg, gencpp" RESULT_VARIABLE genmsg_missing
                    OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(ROSCPP_FOUND AND FRAS_ROS_PYTHON AND NOT genmsg_missing AND FRAS_GENCPP_SCRIPT AND FRAS_GENCPP_TEMPLATES
     AND FRAS_STD_MSGS_DIR)
    set(FRAS_HAVE_ROS ON)
  else()
    message(STATUS "ROS 1 not found (roscpp, std/geometry/sensor msgs, python3-genmsg, python3-gencpp): "
                   "the ros module, `fras psm` and `--robot ros` are not built")
  endif()
endif()
