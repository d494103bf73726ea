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
  src/video_writer.cpp
  src/codec_loader.cpp)
target_include_directories(myxo_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(myxo_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(myxo_render PRIVATE GL_GLEXT_PROTOTYPES
  MYXO_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
target_link_libraries(myxo_render PUBLIC myxo_core opencv_core opencv_imgproc opencv_freetype
  PRIVATE PkgConfig::OSMESA Threads::Threads ${CMAKE_DL_LIBS})

# The encoders (imgcodecs, videoio: ~180 shared libraries with FFmpeg and GStreamer) in a module
# that the renderer loads on first use (src/codec.hpp), so that a myxo process which writes no
# image does not pay 0.25 s to load them.
add_library(myxo_codec MODULE src/codec_module.cpp)
target_link_libraries(myxo_codec PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
target_include_directories(myxo_codec SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_source_files_properties(src/codec_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS "MYXO_CODEC_MODULE=\"$<TARGET_FILE:myxo_codec>\"")
add_dependencies(myxo_render myxo_codec)
