// tnav_image_compare RENDER BASELINE_NAME: exits 0 when RENDER matches the baseline (see
// image_compare.hpp for the tolerance), 1 with a message and the render and difference kept.

#include "image_compare.hpp"

#include <iostream>

int main(int argc, char** argv)
{
  if (argc != 3)
  {
    std::cerr << "usage: tnav_image_compare RENDER.png BASELINE_NAME.png\n";
    return 2;
  }
  const std::string failure = tnav::viz::test::compare_to_baseline(argv[1], argv[2]);
  if (!failure.empty())
  {
    std::cerr << failure << '\n';
    return 1;
  }
  std::cout << argv[1] << " matches " << argv[2] << '\n';
  return 0;
}
