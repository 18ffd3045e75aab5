# tnav_viz: the 3D ENU scene, off-screen snapshots, the interactive viewer and plots, on VTK.
# Public headers (include/tnav/viz/) include no VTK header; sources may.
# VTK, OpenGL (EGL) and X11 are found in the top CMakeLists.txt, so that the tests see their targets.

add_library(tnav_viz
  src/egl_render_window.cpp
  src/plot.cpp
  src/render_window.cpp
  src/scene_actors.cpp
  src/scene_camera.cpp
  src/scene_ground.cpp
  src/scene_overlays.cpp
  src/scene_tracks.cpp
  src/scene_view.cpp
  src/snapshot.cpp
  src/viewer.cpp
)
add_library(tnav::viz ALIAS tnav_viz)
target_include_directories(tnav_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tnav_viz
  PUBLIC tnav::core
  PRIVATE tnav::options ${VTK_LIBRARIES} OpenGL::EGL OpenGL::OpenGL X11::X11 fmt::fmt)
# VTK's object factories (OpenGL2 render windows, FreeType text, context 2D) register themselves
# from the translation units that include their module headers.
vtk_module_autoinit(TARGETS tnav_viz MODULES ${VTK_LIBRARIES})
# Where Mesa's DRI drivers are: under AddressSanitizer the EGL window keeps swrast_dri.so loaded
# so that LeakSanitizer can name it (egl_render_window.cpp).
target_compile_definitions(tnav_viz PRIVATE TNAV_MESA_DRI_DIR="/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri")
target_link_libraries(tnav_viz PRIVATE ${CMAKE_DL_LIBS})

# Internal headers and VTK for the viz tests, which drive the VTK side directly.
add_library(tnav_viz_internal INTERFACE)
add_library(tnav::viz_internal ALIAS tnav_viz_internal)
target_include_directories(tnav_viz_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tnav_viz_internal INTERFACE tnav::viz ${VTK_LIBRARIES})
