/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Draws the benchmark's time-against-voxels plot (log-log, one panel per preset, one line per step) with VTK's
// vtkChartXY and writes it as a PNG. It renders off-screen but needs an X display: run it under xvfb-run.
//
//   smsmBenchmarkPlot plot-data.tsv time-vs-size.png
//
// plot-data.tsv: lines "panel<TAB>series<TAB>voxels<TAB>seconds" (written by smsmSuiteBenchmark report).

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartMatrix.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkVector.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

int
main(int argc, char * argv[])
{
  if (argc != 3)
  {
    std::fprintf(stderr, "usage: %s plot-data.tsv output.png\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in)
  {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  // panel -> series (in order of appearance) -> points
  std::map<std::string, std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>> panels;
  std::string                                                                                        line;
  while (std::getline(in, line))
  {
    std::stringstream        ss(line);
    std::vector<std::string> f;
    std::string              field;
    while (std::getline(ss, field, '\t'))
    {
      f.push_back(field);
    }
    if (f.size() != 4)
    {
      continue;
    }
    const double x = std::atof(f[2].c_str()), y = std::atof(f[3].c_str());
    if (!(x > 0.0) || !(y > 0.0))
    {
      continue;
    }
    auto & series = panels[f[0]];
    auto   it = series.begin();
    for (; it != series.end() && it->first != f[1]; ++it)
    {}
    if (it == series.end())
    {
      series.emplace_back(f[1], std::vector<std::pair<double, double>>());
      it = series.end() - 1;
    }
    it->second.emplace_back(x, y);
  }
  if (panels.empty())
  {
    std::fprintf(stderr, "no data in %s\n", argv[1]);
    return 1;
  }

  const int              width = 700 * static_cast<int>(panels.size());
  const int              height = 620;
  vtkNew<vtkContextView> view;
  vtkNew<vtkChartMatrix> matrix;
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(width, height);
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  view->GetScene()->AddItem(matrix);
  matrix->SetSize(vtkVector2i(static_cast<int>(panels.size()), 1));
  matrix->SetGutter(vtkVector2f(90.0f, 60.0f));
  matrix->SetBorders(80, 60, 20, 40);

  const unsigned char colours[][3] = { { 31, 119, 180 },  { 255, 127, 14 }, { 44, 160, 44 }, { 214, 39, 40 },
                                       { 148, 103, 189 }, { 0, 0, 0 },      { 140, 86, 75 }, { 127, 127, 127 },
                                       { 188, 189, 34 },  { 23, 190, 207 } };
  int                 column = 0;
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const auto & panel : panels)
  {
    vtkChartXY * chart = vtkChartXY::SafeDownCast(matrix->GetChart(vtkVector2i(column++, 0)));
    chart->SetTitle("Model generation, " + panel.first + " preset: time against volume size");
    chart->GetTitleProperties()->SetFontSize(15);
    chart->SetShowLegend(true);
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::LEFT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
    chart->GetLegend()->GetLabelProperties()->SetFontSize(12);
    double ymin = 1e300, ymax = 0.0, xmin = 1e300, xmax = 0.0;
    int    index = 0;
    for (const auto & series : panel.second)
    {
      vtkNew<vtkDoubleArray> xs, ys;
      xs->SetName("voxels");
      ys->SetName(series.first.c_str());
      for (const auto & p : series.second)
      {
        xs->InsertNextValue(p.first);
        ys->InsertNextValue(p.second);
        ymin = std::min(ymin, p.second);
        ymax = std::max(ymax, p.second);
        xmin = std::min(xmin, p.first);
        xmax = std::max(xmax, p.first);
      }
      auto table = vtkSmartPointer<vtkTable>::New();
      table->AddColumn(xs);
      table->AddColumn(ys);
      tables.push_back(table);
      vtkPlot *    plot = chart->AddPlot(vtkChart::LINE);
      const auto & c = colours[index % 10];
      const bool   peer = series.first.rfind("peer", 0) == 0;
      plot->SetInputData(table, 0, 1);
      plot->SetColor(c[0], c[1], c[2], 255);
      plot->SetWidth(series.first == "whole generation" ? 4.0f : 2.0f);
      plot->GetPen()->SetLineType(peer ? vtkPen::DASH_LINE : vtkPen::SOLID_LINE);
      if (series.first.rfind("reference", 0) == 0)
      {
        plot->SetColor(150, 150, 150, 255);
        plot->GetPen()->SetLineType(vtkPen::DOT_LINE);
        plot->SetWidth(2.0f);
      }
      ++index;
    }
    vtkAxis * x = chart->GetAxis(vtkAxis::BOTTOM);
    vtkAxis * y = chart->GetAxis(vtkAxis::LEFT);
    x->SetTitle("voxels");
    y->SetTitle("seconds (median)");
    x->SetLogScale(true);
    y->SetLogScale(true);
    x->SetBehavior(vtkAxis::FIXED);
    y->SetBehavior(vtkAxis::FIXED);
    x->SetRange(xmin / 1.5, xmax * 1.5);
    y->SetRange(ymin / 3.0, ymax * 30.0); // room for the legend above the lines
    x->GetTitleProperties()->SetFontSize(13);
    y->GetTitleProperties()->SetFontSize(13);
  }
  view->GetRenderWindow()->Render();

  vtkNew<vtkWindowToImageFilter> capture;
  capture->SetInput(view->GetRenderWindow());
  capture->ReadFrontBufferOff();
  capture->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(argv[2]);
  writer->SetInputConnection(capture->GetOutputPort());
  writer->Write();
  std::printf("wrote %s\n", argv[2]);
  return 0;
}
