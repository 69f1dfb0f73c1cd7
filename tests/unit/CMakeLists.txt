# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
flowarrest_test(box_test unit box_test.cpp)
flowarrest_test(neighbor_list_test unit neighbor_list_test.cpp)
