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
