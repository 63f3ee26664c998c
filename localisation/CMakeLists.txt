# ICP, LOCALISES, pruning, the repeat localiser, the envelope GP (issues to come).
add_library(tnr_localisation INTERFACE)
add_library(tnr::localisation ALIAS tnr_localisation)
target_link_libraries(tnr_localisation INTERFACE tnr::mapping tnr::firmware_iface)
