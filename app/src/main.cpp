#include "cli.hpp"

int main(int argc, char** argv)
{
  return tnav::app::run(argc, argv);
}
