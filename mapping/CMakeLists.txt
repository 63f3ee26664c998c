# The fixed-memory extended elevation map and the topometric map (issues to come).
# Declared now so the dependency direction of the design card is fixed from the start.
add_library(tnr_mapping INTERFACE)
add_library(tnr::mapping ALIAS tnr_mapping)
target_link_libraries(tnr_mapping INTERFACE tnr::firmware_iface)
