# Off-screen renderer: knows frames, not forces. OSMesa (llvmpipe) + OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio freetype)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Threads REQUIRED)  # capsule_raster composites on std::threads

add_library(myxo_render STATIC
  src/osmesa_context.cpp
  src/gl_util.cpp
  src/camera.cpp
  src/cell_buffers.cpp
  src/capsule_geometry.cpp
  src/capsule_raster.cpp
  src/tile_pass.cpp
  src/floor_pass.cpp
  src/colour_maps.cpp
  src/colour_bar.cpp
  src/text_overlay.cpp
  src/options.cpp
  src/scene.cpp
  src/renderer.cpp
  src/test_scenes.cpp
  src/video_writer.cpp)
target_include_directories(myxo_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(myxo_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(myxo_render PRIVATE GL_GLEXT_PROTOTYPES
  MYXO_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
target_link_libraries(myxo_render PUBLIC myxo_core opencv_core opencv_imgproc opencv_imgcodecs
  opencv_videoio opencv_freetype PRIVATE PkgConfig::OSMESA Threads::Threads)
