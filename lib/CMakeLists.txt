# One library target per stage: sam_<stage>. A stage's folder is optional so that
# stages can land one at a time; the order is the dependency order.
# The public headers, for the targets built here; the installed targets get include/ instead
# (cmake/SamInstall.cmake), so the exported package names no path of this tree.
set(SAM_INCLUDE_DIR $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# nav (planner, localisation inference, runtime) and sim (the navigation simulator) need no
# LibTorch: the GLN runs from exported weights, so sam-nav starts fast and stays small.
set(SAM_STAGES graph io cli eval draw synth osm edit nav sim)
if(SAM_WITH_TORCH)
  list(APPEND SAM_STAGES nn nodes edges train roads)
endif()
foreach(stage IN LISTS SAM_STAGES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${stage}/CMakeLists.txt)
    add_subdirectory(src/${stage})
  endif()
endforeach()
