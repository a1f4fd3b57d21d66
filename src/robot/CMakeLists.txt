# Module robot: dVRK PSM kinematics, the CRTK-named arm interface and the simulated PSM.
fras_module(robot DEPENDS core)
target_sources(fras_robot PRIVATE trapezoid.cpp psm_kinematics.cpp simulated_psm.cpp psm_setup.cpp arm_pair.cpp)
target_link_libraries(fras_robot PRIVATE fmt::fmt)
