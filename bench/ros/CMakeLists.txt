# The robot link over loopback (bench/ros/run.sh starts roscore and two fras psm nodes).
if(NOT FRAS_HAVE_ROS)
  return()
endif()
add_executable(ros_link_bench ros_link_bench.cpp)
target_link_libraries(ros_link_bench PRIVATE fras::fras fras_allocator fras_warnings fmt::fmt)
target_compile_definitions(ros_link_bench PRIVATE FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
