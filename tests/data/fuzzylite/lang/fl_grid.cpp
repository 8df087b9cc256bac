// Evaluates an FLL engine with fuzzylite on a grid of inputs and prints the inputs and every
// output as CSV, each number with %.17g (17 significant digits: it reads back to the same
// double); a NaN output is printed as `nan`.
// Build: g++ -O2 -std=c++11 -o /tmp/fl_grid fl_grid.cpp -lfuzzylite
// Run:   /tmp/fl_grid ENGINE.fll POINTS > ENGINE.csv
// Each input takes POINTS values from 10 % of its range below its minimum to 10 % above its
// maximum; the last input varies fastest. Rows are evaluated in order by one engine, so that
// `lock-previous` sees the previous row. Refuses an engine that is not ready or has a rule that
// did not load (fuzzylite's importer only logs those).
#include <fl/Headers.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

static void print(double x) {
    if (x != x) std::printf("nan");
    else std::printf("%.17g", x);
}

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: fl_grid ENGINE.fll POINTS\n";
        return 2;
    }
    fl::Engine* engine = fl::FllImporter().fromFile(argv[1]);
    std::string status;
    if (not engine->isReady(&status)) {
        std::cerr << argv[1] << ": engine not ready: " << status << "\n";
        return 1;
    }
    for (std::size_t b = 0; b < engine->numberOfRuleBlocks(); ++b) {
        fl::RuleBlock* block = engine->getRuleBlock(b);
        for (std::size_t r = 0; r < block->numberOfRules(); ++r) {
            if (not block->getRule(r)->isLoaded()) {
                std::cerr << argv[1] << ": rule not loaded: " << block->getRule(r)->getText() << "\n";
                return 1;
            }
        }
    }
    const int points = std::atoi(argv[2]);
    const std::size_t n = engine->numberOfInputVariables();
    std::vector<double> lo(n), hi(n);
    for (std::size_t i = 0; i < n; ++i) {
        fl::InputVariable* v = engine->getInputVariable(i);
        double w = v->getMaximum() - v->getMinimum();
        lo[i] = v->getMinimum() - 0.1 * w;
        hi[i] = v->getMaximum() + 0.1 * w;
        std::printf("%s,", v->getName().c_str());
    }
    for (std::size_t o = 0; o < engine->numberOfOutputVariables(); ++o)
        std::printf("%s%s", o ? "," : "", engine->getOutputVariable(o)->getName().c_str());
    std::printf("\n");
    std::vector<int> k(n, 0);
    long total = 1;
    for (std::size_t i = 0; i < n; ++i) total *= points;
    for (long row = 0; row < total; ++row) {
        long rest = row;
        for (std::size_t i = n; i-- > 0;) {
            k[i] = rest % points;
            rest /= points;
        }
        std::vector<double> x(n);
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = lo[i] + (hi[i] - lo[i]) * k[i] / (points - 1);
            engine->getInputVariable(i)->setValue(x[i]);
        }
        engine->process();
        for (std::size_t i = 0; i < n; ++i) {
            print(x[i]);
            std::printf(",");
        }
        for (std::size_t o = 0; o < engine->numberOfOutputVariables(); ++o) {
            if (o) std::printf(",");
            print(engine->getOutputVariable(o)->getValue());
        }
        std::printf("\n");
    }
    delete engine;
    return 0;
}
