vmpc_library(predictor
  SOURCES src/conv_lstm.cc src/video_predictor.cc src/video_discriminator.cc src/learned_predictor.cc src/flow_step.cc
          src/grow.cc src/upsample.cc src/lstm_gates.cc src/ensemble_predictor.cc
  PUBLIC_DEPS vmpc::flow vmpc::dataset vmpc::config
  PRIVATE_DEPS vmpc::run_folder)

# The flow step's, the conv-LSTM gates' and the ×2 up-sampling's kernels
# (src/flow_step.h, src/lstm_gates.h, src/upsample.h): x86-64 with AVX2 + FMA,
# chosen at run time, and Sleef's exp (the one ATen's softmax calls; Debian's
# libsleef3 comes with LibTorch, without a development package, hence the
# file name). Without either, the predictor runs ATen's unfused path.
find_library(VMPC_SLEEF_LIBRARY NAMES sleef libsleef.so.3)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND VMPC_SLEEF_LIBRARY)
  target_sources(vmpc_predictor PRIVATE src/flow_step_avx2.cc src/lstm_gates_avx2.cc src/upsample_avx2.cc)
  set_source_files_properties(src/flow_step_avx2.cc src/lstm_gates_avx2.cc src/upsample_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  target_compile_definitions(vmpc_predictor PRIVATE VMPC_FUSED_FLOW_STEP)
  target_link_libraries(vmpc_predictor PRIVATE ${VMPC_SLEEF_LIBRARY})
else()
  message(STATUS "vmpc: the fused flow step is off (needs x86-64, GCC or Clang, and libsleef): the predictor uses ATen's kernels")
endif()

# OpenMP for the kernels' at::parallel_for: it is an inline template of ATen's
# headers that runs serially in a translation unit compiled without OpenMP
# (ATen/ParallelOpenMP.h); Debian's LibTorch runs on GCC's libgomp, which this
# links too (a LibTorch that bundles its own libgomp runs two OpenMP pools).
# Without it the kernels run on one thread.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(vmpc_predictor PRIVATE OpenMP::OpenMP_CXX)
else()
  message(STATUS "vmpc: no OpenMP: the predictor's own kernels run on one thread")
endif()

vmpc_test(predictor
  SOURCES tests/conv_lstm_test.cc tests/video_predictor_test.cc tests/video_discriminator_test.cc tests/learned_predictor_test.cc
          tests/flow_step_test.cc tests/grow_test.cc tests/upsample_test.cc tests/lstm_gates_test.cc
          tests/ensemble_predictor_test.cc
  DEPS vmpc::predictor)
if(TARGET predictor_test)
  target_include_directories(predictor_test PRIVATE src)  # tests of the private kernels' headers (flow_step.h, ...)
endif()
