// Evaluates an FLL engine with fuzzylite on a CSV of inputs and prints the inputs and every
// output as CSV, each number with %.17g (so that it reads back to the same double).
// Build: g++ -O2 -std=c++11 -o /tmp/eval_fll eval_fll.cpp -lfuzzylite
// Run:   /tmp/eval_fll ENGINE.fll inputs.csv > ENGINE.csv
// The inputs CSV has a header naming input variables (in the engine's order), then one row per
// evaluation. A NaN output (fuzzylite's result when rules fire but the defuzzifier cannot
// compute) is printed as `nan`.
#include <fl/Headers.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: eval_fll ENGINE.fll INPUTS.csv\n";
        return 2;
    }
    fl::Engine* engine = fl::FllImporter().fromFile(argv[1]);
    std::string status;
    if (not engine->isReady(&status)) {
        std::cerr << "engine not ready: " << status << "\n";
        return 1;
    }
    std::ifstream in(argv[2]);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    {
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) names.push_back(cell);
    }
    if (names.size() != engine->numberOfInputVariables()) {
        std::cerr << "the header names " << names.size() << " inputs, the engine has "
                  << engine->numberOfInputVariables() << "\n";
        return 1;
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (engine->getInputVariable(i)->getName() != names[i]) {
            std::cerr << "column " << i << " is `" << names[i] << "`, input " << i << " is `"
                      << engine->getInputVariable(i)->getName() << "`\n";
            return 1;
        }
    }
    for (std::size_t i = 0; i < names.size(); ++i) std::printf("%s,", names[i].c_str());
    for (std::size_t o = 0; o < engine->numberOfOutputVariables(); ++o)
        std::printf("%s%s", o ? "," : "", engine->getOutputVariable(o)->getName().c_str());
    std::printf("\n");
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::stringstream ss(line);
        std::string cell;
        std::vector<double> x;
        while (std::getline(ss, cell, ',')) x.push_back(std::strtod(cell.c_str(), nullptr));
        if (x.size() != names.size()) {
            std::cerr << "row `" << line << "` has " << x.size() << " values\n";
            return 1;
        }
        for (std::size_t i = 0; i < x.size(); ++i) engine->getInputVariable(i)->setValue(x[i]);
        engine->process();
        for (std::size_t i = 0; i < x.size(); ++i) std::printf("%.17g,", x[i]);
        for (std::size_t o = 0; o < engine->numberOfOutputVariables(); ++o)
            std::printf("%s%.17g", o ? "," : "", engine->getOutputVariable(o)->getValue());
        std::printf("\n");
    }
    delete engine;
    return 0;
}
