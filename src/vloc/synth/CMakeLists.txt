# The synthetic test world (issue #3): a garage level rendered with OpenGL through Mesa's
# llvmpipe, headless (EGL surfaceless). Debian packages: libegl-dev libopengl-dev libgl1-mesa-dri.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

vloc_add_library(synth
  SOURCES
    texture.cc
    texture_library.cc
    world.cc
    lamp_volume.cc
    lightmap.cc
    gl_renderer.cc
    session.cc
    session_renderer.cc
    synth.cc
    check.cc
  PUBLIC_DEPS vloc::geometry vloc::util Eigen3::Eigen opencv_core
  PRIVATE_DEPS vloc::dataset vloc::camera
               OpenGL::OpenGL OpenGL::EGL)

vloc_add_test(NAME vloc_synth_test
  SOURCES
    world_test.cc
    lamp_volume_test.cc
    lightmap_test.cc
    gl_renderer_test.cc
    synth_test.cc
  DEPS vloc::synth vloc::dataset vloc::testing vloc::features vloc::matching opencv_core)

vloc_add_benchmark(NAME vloc_synth_benchmark
  SOURCES synth_benchmark.cc
  DEPS vloc::synth)
