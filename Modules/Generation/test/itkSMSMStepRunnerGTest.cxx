/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// SMSMStepRunner: independent steps run at the same time, the owner's progress events come from the calling
// thread only and never go back, an abort of the owner stops the steps on every thread, and the first real
// error (not an abort it caused) is what Run() throws. And the generator, which runs its submodel steps so,
// reports progress from the calling thread only.

#include "itkSMSMAbort.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMStepRunner.h"
#include "itkSimpleDataObjectDecorator.h"
#include "itkStableMassSpringModelGenerator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace
{

/** A step that reports its progress in `steps` equal parts, pausing between them, and can fail part way. */
class TestStep : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TestStep);
  using Self = TestStep;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(TestStep, itk::ProcessObject);

  unsigned int              steps{ 10 };
  std::chrono::microseconds pause{ 0 };
  int                       failAt{ -1 };   // the step at which it throws (-1: never)
  std::function<void()>     atStart;        // called first in GenerateData
  std::thread::id           thread;         // the thread it ran on
  std::atomic<unsigned int> completed{ 0 }; // steps done
  using OutputType = itk::SimpleDataObjectDecorator<int>;

protected:
  TestStep()
  {
    this->SetNumberOfRequiredOutputs(1);
    this->SetNthOutput(0, OutputType::New().GetPointer());
  }
  ~TestStep() override = default;

  void
  GenerateData() override
  {
    thread = std::this_thread::get_id();
    if (atStart)
    {
      atStart();
    }
    for (unsigned int i = 0; i < steps; ++i)
    {
      if (static_cast<int>(i) == failAt)
      {
        itkExceptionMacro("broken at step " << i);
      }
      std::this_thread::sleep_for(pause);
      ++completed;
      itk::SMSMUpdateProgressOrAbort(this, static_cast<double>(i + 1) / steps);
    }
  }
};

/** The owner whose progress the runner reports (it is never updated itself). */
class TestOwner : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TestOwner);
  using Self = TestOwner;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(TestOwner, itk::ProcessObject);

protected:
  TestOwner() = default;
  ~TestOwner() override = default;
};

/** Records the owner's progress events: value and thread. */
struct ProgressLog
{
  std::mutex                   mutex;
  std::vector<float>           values;
  std::vector<std::thread::id> threads;

  void
  Attach(itk::ProcessObject * owner)
  {
    owner->AddObserver(itk::ProgressEvent(), [this, owner](const itk::EventObject &) {
      std::lock_guard<std::mutex> lock(mutex);
      values.push_back(owner->GetProgress());
      threads.push_back(std::this_thread::get_id());
    });
  }
};

std::function<void()>
UpdateOf(itk::ProcessObject * step)
{
  return [step]() { step->Update(); };
}

} // namespace

// Two steps, two threads: the second runs while the first waits for it (a runner that ran them one after the
// other would leave the first waiting until its deadline). All progress events of the owner
// come from the calling thread, never go back, and end at the sum of the weights.
TEST(SMSMStepRunner, RunsIndependentStepsAtTheSameTime)
{
  auto        owner = TestOwner::New();
  ProgressLog log;
  log.Attach(owner);
  auto first = TestStep::New();
  auto second = TestStep::New();
  second->steps = 20;
  second->pause = std::chrono::microseconds(2000);
  std::atomic<bool> secondStarted{ false };
  bool              waitedInVain = false;
  second->atStart = [&]() { secondStarted = true; };
  first->atStart = [&]() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!secondStarted && std::chrono::steady_clock::now() < deadline)
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    waitedInVain = !secondStarted;
  };
  {
    itk::SMSMStepRunner runner(owner);
    runner.Observe(first, 0.25f);
    runner.Observe(second, 0.75f);
    runner.Run({ UpdateOf(first), UpdateOf(second) }, 2);
  }
  EXPECT_FALSE(waitedInVain) << "the second step did not start while the first ran";
  EXPECT_NE(first->thread, second->thread);
  // Either may start first; with two threads one of them is the calling thread.
  EXPECT_TRUE(first->thread == std::this_thread::get_id() || second->thread == std::this_thread::get_id());
  EXPECT_EQ(first->completed, 10u);
  EXPECT_EQ(second->completed, 20u);
  ASSERT_FALSE(log.values.empty());
  for (std::size_t i = 0; i < log.values.size(); ++i)
  {
    EXPECT_EQ(log.threads[i], std::this_thread::get_id()) << "event " << i << " from another thread";
    if (i > 0)
    {
      EXPECT_GE(log.values[i], log.values[i - 1]) << "progress went back at event " << i;
    }
  }
  EXPECT_FLOAT_EQ(log.values.back(), 1.0f);
}

// One thread: the steps run in order on the calling thread; progress reaches the weights' sum.
TEST(SMSMStepRunner, OneThreadRunsTheStepsInOrder)
{
  auto                               owner = TestOwner::New();
  std::vector<TestStep *>            order;
  std::vector<TestStep::Pointer>     steps;
  itk::SMSMStepRunner                runner(owner);
  std::vector<std::function<void()>> tasks;
  for (int i = 0; i < 4; ++i)
  {
    steps.push_back(TestStep::New());
    TestStep * step = steps.back();
    step->atStart = [&order, step]() { order.push_back(step); };
    runner.Observe(step, 0.1f);
    tasks.push_back(UpdateOf(step));
  }
  runner.Run(tasks, 1);
  ASSERT_EQ(order.size(), 4u);
  for (int i = 0; i < 4; ++i)
  {
    EXPECT_EQ(order[i], steps[i].GetPointer());
    EXPECT_EQ(steps[i]->thread, std::this_thread::get_id());
  }
  EXPECT_NEAR(owner->GetProgress(), 0.4f, 1e-4f);
}

// An observer of the owner asks for an abort: the step on the other thread stops too, long before its end,
// and Run() throws itk::ProcessAborted. Steps not yet started do not run.
TEST(SMSMStepRunner, AbortOfTheOwnerStopsEveryThread)
{
  auto owner = TestOwner::New();
  owner->AddObserver(itk::ProgressEvent(), [&owner](const itk::EventObject &) {
    if (owner->GetProgress() > 0.05f)
    {
      owner->AbortGenerateDataOn();
    }
  });
  std::vector<TestStep::Pointer>     steps;
  std::vector<std::function<void()>> tasks;
  itk::SMSMStepRunner                runner(owner);
  for (int i = 0; i < 3; ++i)
  {
    steps.push_back(TestStep::New());
    steps.back()->steps = 5000;
    steps.back()->pause = std::chrono::microseconds(200);
    runner.Observe(steps.back(), 1.0f / 3.0f);
    tasks.push_back(UpdateOf(steps.back()));
  }
  EXPECT_THROW(runner.Run(tasks, 2), itk::ProcessAborted);
  EXPECT_LT(steps[0]->completed, 5000u);
  EXPECT_LT(steps[1]->completed, 5000u) << "the step on the other thread ran to its end";
  EXPECT_EQ(steps[2]->completed, 0u) << "a step not started when the abort came still ran";
  EXPECT_LT(owner->GetProgress(), 0.5f);
}

// A step on the other thread fails: the step on the calling thread is stopped (aborted), and Run() throws the
// real error, not the abort it caused, although the aborted step comes first in task order.
TEST(SMSMStepRunner, RealErrorWinsOverTheAbortItCaused)
{
  auto owner = TestOwner::New();
  auto slow = TestStep::New();
  auto failing = TestStep::New();
  slow->steps = 5000;
  slow->pause = std::chrono::microseconds(200);
  failing->steps = 20;
  failing->failAt = 5;
  itk::SMSMStepRunner runner(owner);
  runner.Observe(slow, 0.5f);
  runner.Observe(failing, 0.5f);
  std::string message;
  try
  {
    runner.Run({ UpdateOf(slow), UpdateOf(failing) }, 2);
  }
  catch (const itk::ProcessAborted & e)
  {
    message = std::string("aborted: ") + e.GetDescription();
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  EXPECT_NE(message.find("broken at step 5"), std::string::npos) << message;
  EXPECT_LT(slow->completed, 5000u) << "the other step was not stopped";
}

// A run that failed does not stop the next run of the same runner: its steps run to their end.
TEST(SMSMStepRunner, NextRunStartsAfresh)
{
  auto owner = TestOwner::New();
  auto failing = TestStep::New();
  failing->failAt = 2;
  auto                later = TestStep::New();
  itk::SMSMStepRunner runner(owner);
  runner.Observe(failing, 0.5f);
  runner.Observe(later, 0.5f);
  EXPECT_THROW(runner.Run({ UpdateOf(failing) }, 2), itk::ExceptionObject);
  ASSERT_NO_THROW(runner.Run({ UpdateOf(later) }, 2));
  EXPECT_EQ(later->completed, 10u);
}

// An observer of the owner throws while the calling thread relays the progress of the other thread's step: Run()
// waits for that step to end and then throws the observer's exception (it does not leave a running thread behind,
// which would end the program).
TEST(SMSMStepRunner, ObserverExceptionWaitsForTheOtherThread)
{
  auto owner = TestOwner::New();
  owner->AddObserver(itk::ProgressEvent(),
                     [](const itk::EventObject &) { itkGenericExceptionMacro("observer failed"); });
  std::atomic<int>    ended{ 0 };
  itk::SMSMStepRunner runner(owner);
  std::string         message;
  try
  {
    runner.Run({ [&ended]() { ++ended; },
                 [&ended]() {
                   std::this_thread::sleep_for(std::chrono::milliseconds(50));
                   ++ended;
                 } },
               2);
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  EXPECT_NE(message.find("observer failed"), std::string::npos) << message;
  EXPECT_EQ(ended, 2) << "Run() returned before both steps ended";
}

// A task with a prerequisite starts only after that task has ended, and a free thread meanwhile takes a later
// task that is ready instead of waiting: tasks {long, short, after the long, short} on two threads run the last
// one while the long one still runs.
TEST(SMSMStepRunner, PrerequisitesOrderTasksWithoutHoldingThreads)
{
  using Clock = std::chrono::steady_clock;
  auto                           owner = TestOwner::New();
  itk::SMSMStepRunner            runner(owner);
  std::mutex                     mutex;
  std::vector<Clock::time_point> starts(4), ends(4);
  const auto                     task = [&](std::size_t i, std::chrono::milliseconds length) {
    return [&, i, length]() {
      {
        std::lock_guard<std::mutex> lock(mutex);
        starts[i] = Clock::now();
      }
      std::this_thread::sleep_for(length);
      std::lock_guard<std::mutex> lock(mutex);
      ends[i] = Clock::now();
    };
  };
  constexpr auto none = itk::SMSMStepRunner::NoPrerequisite;
  runner.Run({ task(0, std::chrono::milliseconds(300)),
               task(1, std::chrono::milliseconds(1)),
               task(2, std::chrono::milliseconds(1)),
               task(3, std::chrono::milliseconds(1)) },
             2,
             { none, none, 0, none });
  EXPECT_GE(starts[2], ends[0]);
  EXPECT_LT(starts[3], ends[0]) << "the free thread waited for the prerequisite instead of taking the next task";
  // One thread: in order.
  runner.Run({ task(0, std::chrono::milliseconds(1)),
               task(1, std::chrono::milliseconds(1)),
               task(2, std::chrono::milliseconds(1)),
               task(3, std::chrono::milliseconds(1)) },
             1,
             { none, 0, 1, 0 });
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_GE(starts[i], ends[i - 1]);
}

// A prerequisite that fails stops the tasks waiting for it; its own error is what Run() throws. Prerequisites
// that are not earlier tasks, or not one per task, are refused before anything runs.
TEST(SMSMStepRunner, PrerequisitesThatFailOrAreInvalid)
{
  auto owner = TestOwner::New();
  auto failing = TestStep::New();
  failing->failAt = 1;
  auto                waiting = TestStep::New();
  auto                independent = TestStep::New();
  itk::SMSMStepRunner runner(owner);
  runner.Observe(failing, 0.3f);
  runner.Observe(waiting, 0.3f);
  runner.Observe(independent, 0.4f);
  constexpr auto none = itk::SMSMStepRunner::NoPrerequisite;
  std::string    message;
  try
  {
    runner.Run({ UpdateOf(failing), UpdateOf(independent), UpdateOf(waiting) }, 2, { none, none, 0 });
  }
  catch (const itk::ProcessAborted &)
  {
    message = "aborted";
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  EXPECT_NE(message.find("broken at step 1"), std::string::npos) << message;
  EXPECT_EQ(waiting->completed, 0u);
  int ran = 0;
  EXPECT_THROW(runner.Run({ [&ran]() { ++ran; }, [&ran]() { ++ran; } }, 2, { none, 1 }), itk::ExceptionObject);
  EXPECT_THROW(runner.Run({ [&ran]() { ++ran; }, [&ran]() { ++ran; } }, 2, { none }), itk::ExceptionObject);
  EXPECT_EQ(ran, 0);
}

// The generator runs its volumetric and surface steps at the same time: its progress events still come from
// the thread that called Update() only, and never go back; with one work unit it makes the same model.
TEST(SMSMStepRunner, GeneratorReportsProgressFromTheCallingThreadOnly)
{
  itk::SMSMPhantomParameters parameters;
  parameters.size = { { 48, 48, 48 } };
  parameters.spacing = { { 2.8, 2.8, 2.8 } };
  const auto phantom = itk::MakeSMSMPhantom(parameters);
  using GeneratorType = itk::StableMassSpringModelGenerator<itk::SMSMPhantomLabelImageType, itk::SMSMPhantomImageType>;
  auto generator = GeneratorType::New();
  generator->ApplyPreset("ventricle");
  generator->SetSegmentation(phantom.segmentation);
  generator->SetIntensityImage(phantom.image);
  generator->SetNumberOfWorkUnits(2);
  ProgressLog log;
  log.Attach(generator);
  generator->Update();
  EXPECT_GT(generator->GetOutput()->GetNumberOfMasses(), 50u);
  ASSERT_GT(log.values.size(), 10u);
  for (std::size_t i = 0; i < log.values.size(); ++i)
  {
    EXPECT_EQ(log.threads[i], std::this_thread::get_id()) << "event " << i << " from another thread";
    if (i > 0)
    {
      EXPECT_GE(log.values[i], log.values[i - 1]) << "progress went back at event " << i;
    }
  }
  EXPECT_FLOAT_EQ(log.values.back(), 1.0f);

  // One work unit: the steps one after the other, each on one thread; the same model.
  auto serial = GeneratorType::New();
  serial->ApplyPreset("ventricle");
  serial->SetSegmentation(phantom.segmentation);
  serial->SetIntensityImage(phantom.image);
  serial->SetNumberOfWorkUnits(1);
  serial->Update();
  const auto & a = generator->GetOutput()->GetMasses();
  const auto & b = serial->GetOutput()->GetMasses();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    EXPECT_EQ(a[i].position, b[i].position) << "mass " << i;
    EXPECT_EQ(a[i].targetIntensity, b[i].targetIntensity) << "mass " << i;
    EXPECT_EQ(a[i].group, b[i].group) << "mass " << i;
  }
  const auto & p = generator->GetOutput()->GetSprings();
  const auto & q = serial->GetOutput()->GetSprings();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i)
  {
    EXPECT_TRUE(p[i].first == q[i].first && p[i].second == q[i].second && p[i].restLength == q[i].restLength)
      << "spring " << i;
  }
  EXPECT_EQ(generator->GetOutput()->GetFaces().size(), serial->GetOutput()->GetFaces().size());
}
