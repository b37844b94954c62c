#include "unidiff/app/grasp_cli.hpp"

int main(int argc, char** argv) { return unidiff::runGraspCli(argc, argv); }
