# ctest's Package.Build: a fresh deb/ holding the one package CPack makes of the build tree
# (cmake -DCPACK=cpack -DCONFIG=.../CPackConfig.cmake -DOUT=.../deb -P build_deb.cmake).
file(REMOVE_RECURSE "${OUT}")  # an older version's .deb must not be read as this one
execute_process(COMMAND "${CPACK}" -G DEB --config "${CONFIG}" -B "${OUT}" COMMAND_ERROR_IS_FATAL ANY)
