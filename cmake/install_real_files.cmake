# Included last by CMakeLists.txt. The Makefile's workspaces see the repository through a folder of links
# (src/dkff_localization/<entry> -> the repository's <entry>), and CMake installs a link as a link: the installed
# share directory would point back into the source tree. This last install step replaces every link there by a
# copy of what it points to, so that the install space works without the source: catkin's package.xml, and any
# file installed through a link. Install folders from ${DKFF_REPO_DIR} (CMakeLists.txt): on the next install
# CMake cannot put a link where this step left the copy of a folder (files are replaced either way).
install(CODE "
  set(_dkff_share \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}\")
  file(GLOB _dkff_entries LIST_DIRECTORIES true \"\${_dkff_share}/*\")
  foreach(_dkff_entry IN LISTS _dkff_entries)
    if(IS_SYMLINK \"\${_dkff_entry}\")
      get_filename_component(_dkff_target \"\${_dkff_entry}\" REALPATH)
      get_filename_component(_dkff_name \"\${_dkff_entry}\" NAME)
      file(REMOVE \"\${_dkff_entry}\")
      message(STATUS \"Installing: \${_dkff_entry} (a copy of \${_dkff_target})\")
      file(COPY \"\${_dkff_target}\" DESTINATION \"\${_dkff_share}/.dkff_copy\")
      get_filename_component(_dkff_target_name \"\${_dkff_target}\" NAME)
      file(RENAME \"\${_dkff_share}/.dkff_copy/\${_dkff_target_name}\" \"\${_dkff_entry}\")
      file(REMOVE_RECURSE \"\${_dkff_share}/.dkff_copy\")
    endif()
  endforeach()
")
