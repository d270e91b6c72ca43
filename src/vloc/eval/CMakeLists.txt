vloc_add_library(eval
  SOURCES association.cc alignment.cc ate.cc pose_errors.cc rpe.cc statistics.cc
  PUBLIC_DEPS vloc::geometry)

vloc_add_test(NAME vloc_eval_test
  SOURCES association_test.cc statistics_test.cc ate_test.cc rpe_test.cc evo_agreement_test.cc
  DEPS vloc::eval vloc::testing)
