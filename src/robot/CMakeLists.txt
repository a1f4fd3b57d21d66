# Module robot: dVRK PSM kinematics, the CRTK-named arm interface and the simulated PSM.
target_sources(fras PRIVATE trapezoid.cpp psm_kinematics.cpp simulated_psm.cpp psm_setup.cpp)
target_link_libraries(fras PRIVATE fmt::fmt)
