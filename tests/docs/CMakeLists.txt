# The documentation agrees with the code: the command-line reference is what
# the binary's --help prints, every relative link resolves, and the README
# stays a short manual.
add_test(NAME Docs.CliReferenceIsCurrent
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh cli
    ${CMAKE_SOURCE_DIR} $<TARGET_FILE:coplanar>)
add_test(NAME Docs.RelativeLinksResolve
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh links ${CMAKE_SOURCE_DIR})
add_test(NAME Docs.ReadmeIsAShortManual
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh readme ${CMAKE_SOURCE_DIR})
