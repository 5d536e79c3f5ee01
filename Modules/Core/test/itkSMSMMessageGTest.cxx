/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMMessage.h"

#include <gtest/gtest.h>

#include <string>

TEST(SMSMOneLineMessage, RemovesItkPrefixesAndLineBreaks)
{
  EXPECT_EQ(itk::SMSMOneLineMessage("ITK ERROR: Reader(0x55d0c0ffee00): Cannot read 'a.nii'.\nSee the file.\n"),
            "Cannot read 'a.nii'. See the file");
  EXPECT_EQ(itk::SMSMOneLineMessage("plain message..."), "plain message");
  // A parenthesis with an address after the first word is part of the message, not a class prefix.
  EXPECT_EQ(itk::SMSMOneLineMessage("value at (0x10): bad"), "value at (0x10): bad");
}

TEST(SMSMOneLineMessage, KeepsOnlyPrintableShortText)
{
  EXPECT_EQ(itk::SMSMOneLineMessage(std::string("bytes \x01\xff\x7f end")), "bytes ??? end");
  const std::string huge = "range " + std::string(300, '9') + " mm";
  EXPECT_EQ(itk::SMSMOneLineMessage(huge), "range " + std::string(20, '9') + "... mm");
  const std::string longText(2000, 'a');
  const std::string clean = itk::SMSMOneLineMessage(longText);
  EXPECT_EQ(clean, std::string(600, 'a')); // cut to 600; the marker's dots go with the trailing full stops
}

TEST(SMSMOneLineMessage, RemovesPrefixesAndAddressesInsideMessages)
{
  // A message quoting another one keeps no ITK prefix and no pointer address.
  EXPECT_EQ(itk::SMSMOneLineMessage("Cannot read model file 'm.vtp': ITK ERROR: StableMassSpringModel(0x55ab9c3e1210): "
                                    "Invalid model: spring 3 has no mass"),
            "Cannot read model file 'm.vtp': Invalid model: spring 3 has no mass");
  EXPECT_EQ(itk::SMSMOneLineMessage("ITK ERROR: A(0x55ab9c3e1210): outer: ITK ERROR: B(0x7ffd5e8c9a10): inner"),
            "outer: inner");
  EXPECT_EQ(itk::SMSMOneLineMessage("the object (0x00007ffd5e8c9a10) is gone"), "the object is gone");
  EXPECT_EQ(itk::SMSMOneLineMessage("WARNING then ITK WARNING: Filter(0x1234abcd5678): late"), "WARNING then late");
}
