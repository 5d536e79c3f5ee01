# The examples run as tests on a small phantom made by the smsm program, so they cannot rot.
set(_data ${CMAKE_CURRENT_BINARY_DIR}/example-data)
add_test(NAME Example.MakePhantom COMMAND smsm --quiet phantom lv -o ${_data} --size 48 --spacing 3 --seed 3)
set_tests_properties(Example.MakePhantom PROPERTIES FIXTURES_SETUP ExampleData)
add_test(NAME Example.VolumetricSubmodel
  COMMAND VolumetricSubmodel ${_data}/segmentation.nii.gz ${_data}/wall-submodel.vtp ${_data}/marked.nii.gz 9)
add_test(NAME Example.GenerateModel
  COMMAND GenerateModel ${_data}/segmentation.nii.gz ${_data}/image.nii.gz ${_data}/example-model.vtp ventricle)
set_tests_properties(Example.VolumetricSubmodel Example.GenerateModel PROPERTIES FIXTURES_REQUIRED ExampleData)
set_tests_properties(Example.GenerateModel PROPERTIES FIXTURES_SETUP ExampleModel)
add_test(NAME Example.SegmentImage
  COMMAND SegmentImage ${_data}/example-model.vtp ${_data}/image.nii.gz ${_data}/example-segmentation.nii.gz
          ${_data}/example-deformed.vtp)
set_tests_properties(Example.SegmentImage PROPERTIES FIXTURES_REQUIRED "ExampleData;ExampleModel")
