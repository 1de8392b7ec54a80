tapsim_cc_test(NAME tapsim_physics_test LABEL physics
  SRCS model_c_physics_test.cc model_b_physics_test.cc model_d_physics_test.cc model_a_physics_test.cc
  DEPS tapsim_sim)
