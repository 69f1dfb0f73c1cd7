# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
