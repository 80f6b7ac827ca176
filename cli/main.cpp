#include "cli/app.hpp"

int main(int argc, char** argv) { return dem::cli::runApp(argc, argv); }
