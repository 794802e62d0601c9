# An install-time script (install(SCRIPT), first and last install steps of CMakeLists.txt). The Makefile's
# workspaces see the repository through a folder of links (src/dkff_localization/<entry> -> the repository's
# <entry>) and CMake installs a link as a link, so the installed share directory would point back into the
# source tree. DKFF_LINKS_STEP after: every link in the share directory becomes a copy of what it points to.
# before: removes those copies again (CMake cannot install a link where a folder is), so that every install
# starts as the first did. Nothing to do when the source is the repository itself (a user's workspace).
if(NOT DKFF_SHARE_DESTINATION OR NOT DKFF_SOURCE_DIR)
  message(FATAL_ERROR "install_real_files.cmake: DKFF_SHARE_DESTINATION and DKFF_SOURCE_DIR must be set")
endif()
set(_share "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${DKFF_SHARE_DESTINATION}")
file(GLOB _entries LIST_DIRECTORIES true "${_share}/*")
foreach(_entry IN LISTS _entries)
  get_filename_component(_name "${_entry}" NAME)
  if(DKFF_LINKS_STEP STREQUAL "before")
    if(IS_SYMLINK "${DKFF_SOURCE_DIR}/${_name}" AND IS_DIRECTORY "${_entry}" AND NOT IS_SYMLINK "${_entry}")
      file(REMOVE_RECURSE "${_entry}")
    endif()
  elseif(IS_SYMLINK "${_entry}")
    get_filename_component(_target "${_entry}" REALPATH)
    get_filename_component(_target_name "${_target}" NAME)
    file(REMOVE "${_entry}")
    message(STATUS "Installing: ${_entry} (a copy of ${_target})")
    file(COPY "${_target}" DESTINATION "${_share}/.dkff_copy")
    file(RENAME "${_share}/.dkff_copy/${_target_name}" "${_entry}")
    file(REMOVE_RECURSE "${_share}/.dkff_copy")
  endif()
endforeach()
