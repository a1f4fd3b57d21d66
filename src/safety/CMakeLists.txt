# Module safety: the independent safety monitor (hazard table, safe stop) and fault injection; it
# trusts neither the reasoner nor motion control, so it depends on core only (docs/architecture.md, "Modules").
fras_module(safety DEPENDS core)
target_sources(fras_safety PRIVATE hazard.cpp monitor.cpp fault_injector.cpp fault_classes.cpp)
target_link_libraries(fras_safety PRIVATE fmt::fmt)
