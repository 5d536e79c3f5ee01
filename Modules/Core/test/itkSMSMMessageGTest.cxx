/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMMessage.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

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
  const std::string longText(3000, 'a');
  const std::string clean = itk::SMSMOneLineMessage(longText);
  EXPECT_EQ(clean, std::string(2000, 'a')); // cut to 2000; the marker's dots go with the trailing full stops
}

TEST(SMSMOneLineMessage, KeepsDicomUidsWhole)
{
  // Real UIDs hold runs of more than 20 digits; they stay whole so that the user can copy them.
  const std::string a = "1.3.12.2.1107.5.2.32.35162.2012021516474845212223548.0.0.0";
  const std::string b = "2.25.329800735698586629295641978511506172918";
  EXPECT_EQ(itk::SMSMOneLineMessage("series: " + a + " (20 slices); " + b + " (3 slices)."),
            "series: " + a + " (20 slices); " + b + " (3 slices)");
  // A long number with one dot, or a digit run longer than a UID, is still cut.
  EXPECT_EQ(itk::SMSMOneLineMessage("x " + std::string(30, '1') + ".5 y"), "x " + std::string(20, '1') + "....5 y");
  const std::string tooLong = "1.2." + std::string(70, '3');
  EXPECT_EQ(itk::SMSMOneLineMessage(tooLong + " z"), "1.2." + std::string(20, '3') + "... z");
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

namespace
{
/** An object that warns as a filter does (itkWarningMacro: ITK's source location, class name and address). */
class WarningObject : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(WarningObject);
  using Self = WarningObject;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(WarningObject, itk::Object);
  void
  Warn(const std::string & text)
  {
    itkWarningMacro(<< text);
  }

protected:
  WarningObject() = default;
  ~WarningObject() override = default;
};
} // namespace

TEST(SMSMOneLineWarning, RemovesTheSourceLocationTheClassAndTheAddress)
{
  EXPECT_EQ(
    itk::SMSMOneLineWarning("WARNING: In /work/Modules/Generation/include/itkStableMassSpringModelGenerator.hxx, "
                            "line 170\nStableMassSpringModelGenerator (0x5591902dabf0): No sample intensity "
                            "image.\nGive an image.\n\n"),
    "No sample intensity image. Give an image");
  EXPECT_EQ(itk::SMSMOneLineWarning("Plain text\n"), "Plain text");
  EXPECT_EQ(itk::SMSMOneLineWarning("WARNING: In /a/b.cxx, line 3\n\n"), "");
}

TEST(SMSMOneLineOutputWindow, HandsEveryItkWarningToItsCallbackAsOneLine)
{
  const itk::OutputWindow::Pointer previous = itk::OutputWindow::GetInstance();
  auto                             window = itk::SMSMOneLineOutputWindow::New();
  std::vector<std::string>         lines;
  window->SetCallback([&lines](const std::string & line) { lines.push_back(line); });
  itk::OutputWindow::SetInstance(window);
  const bool display = itk::Object::GetGlobalWarningDisplay();
  itk::Object::GlobalWarningDisplayOn();
  auto object = WarningObject::New();
  object->Warn("The adaptation did not converge;\nraise the cap.");
  object->Warn("");
  itk::Object::SetGlobalWarningDisplay(display);
  itk::OutputWindow::SetInstance(previous);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "The adaptation did not converge; raise the cap");
}
