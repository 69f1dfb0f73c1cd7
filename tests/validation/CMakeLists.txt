# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
flowarrest_test(two_sphere_collision_test validation two_sphere_collision_test.cpp)
flowarrest_test(dense_energy_test validation dense_energy_test.cpp)
