// client.cpp - a C++ controller client of the INSTALLED library, built
// with CMake through find_package(crusher) (tests/install/CMakeLists.txt):
//
//   find_package(crusher REQUIRED)
//   target_link_libraries(client_cpp PRIVATE crusher::crusher)
//
// The same runs as client.c, in C++: a small RAII-free wrapper that turns
// return codes into exceptions with cm_strerror, two instances, a refused
// and an accepted re-init, and the tick loop through a HAL port written in
// C++ (C linkage comes from hal.h's extern "C" block).  run.sh compares the
// CSVs it writes with `crusher run --trace ... --csv`.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "client_common.h"
#include "hal.h"

namespace {

cm_model model_a, model_b; // static storage: sizeof is the configuration's
int failures = 0;

void check(bool ok, const char *what, int line)
{
    if (!ok) {
        std::fprintf(stderr, "client_cpp:%d: check failed: %s\n", line, what);
        ++failures;
    }
}
#define CHECK(c) check((c), #c, __LINE__)

class Sensor {
public:
    explicit Sensor(cm_model &m) : m_(m) {}

    void init(const cm_model_params &prm, real_t ph0)
    {
        int rc = cm_model_init(&m_, &prm, ph0);
        if (rc != CM_OK)
            throw std::runtime_error(std::string(cm_param_name(rc)) + ": " +
                                     cm_strerror(rc));
    }

    cm_outputs step(real_t ph)
    {
        cm_outputs o;
        int rc = cm_model_step(&m_, ph, &o);
        if (rc != CM_OK && rc != CM_ERR_SAMPLE)
            throw std::runtime_error(cm_strerror(rc));
        return o;
    }

    bool ready() const { return cm_model_ready(&m_) != 0; }

private:
    cm_model &m_;
};

struct File {
    explicit File(const std::string &path) : f(std::fopen(path.c_str(), "w"))
    {
        if (!f)
            throw std::runtime_error("cannot write " + path);
        cc_csv_header(f);
    }
    ~File() { std::fclose(f); }
    File(const File &) = delete;
    File &operator=(const File &) = delete;
    std::FILE *f;
};

cm_model_params reference()
{
    cm_model_params prm;
    cc_params(&prm);
    return prm;
}

void two_instances(const std::string &dir)
{
    Sensor a(model_a), b(model_b);
    a.init(reference(), cc_sample(1, 1.2));
    b.init(reference(), cc_sample(1, 1.4));
    File fa(dir + "/a.csv"), fb(dir + "/b.csv");
    for (int k = 1; k <= CC_TICKS; ++k) {
        cm_outputs oa = a.step(cc_sample(k, 1.2));
        cm_outputs ob = b.step(cc_sample(k, 1.4));
        cc_csv_row(fa.f, &oa);
        cc_csv_row(fb.f, &ob);
    }
}

void reinit()
{
    Sensor a(model_a);
    cm_model_params bad = reference();
    bad.flow.tol = 0; // was reported as "flow" before the parameter table
    unsigned long long h = cc_hash(&model_a, sizeof model_a);
    try {
        a.init(bad, 0.7f);
        CHECK(false);
    } catch (const std::runtime_error &e) {
        std::printf("client_cpp: refused re-init: %s\n", e.what());
        CHECK(std::strncmp(e.what(), "tol:", 4) == 0);
    }
    CHECK(cc_hash(&model_a, sizeof model_a) == h);
    CHECK(a.ready());
}

// ---- the client's own HAL port (C linkage from hal.h) ----------------------
int port_k = 0;
std::FILE *port_csv = nullptr;

} // namespace

uint64_t hal_time_us(void) { return static_cast<uint64_t>(port_k) * 50000u; }
uint32_t hal_cycles(void) { return static_cast<uint32_t>(port_k) * 1000u; }

int hal_read_sample(real_t *ph)
{
    if (port_k >= CC_TICKS)
        return HAL_SAMPLE_END;
    if (++port_k == CC_READ_FAIL)
        return HAL_SAMPLE_ERROR;
    *ph = cc_sample(port_k, 1.2);
    return HAL_SAMPLE_OK;
}

int hal_publish(const cm_outputs *out)
{
    cc_csv_row(port_csv, out);
    return 0;
}

void hal_log(int, const char *) {}

namespace {

void tick_loop(const std::string &dir)
{
    Sensor a(model_a);
    a.init(reference(), cc_sample(1, 1.2));
    File f(dir + "/loop.csv");
    port_k = 0;
    port_csv = f.f;
    cm_loop_stats st;
    CHECK(cm_tick_loop(&model_a, 1000u, &st) == CM_OK);
    CHECK(st.ticks == CC_TICKS - 1 && st.rejected == 5 && st.read_errors == 1);
}

} // namespace

int main(int argc, char **argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: client_cpp OUTDIR\n");
        return 2;
    }
    try {
        CHECK(cm_abi_check() == CM_OK);
        std::printf("client_cpp: sizeof(cm_model) %lu, capacity %ux%u\n",
                    static_cast<unsigned long>(sizeof(cm_model)),
                    cm_abi_library()->max_nx, cm_abi_library()->max_ny);
        const std::string dir = argv[1];
        CHECK(cc_write_trace((dir + "/trace_a.csv").c_str(), 1.2, 0) == 0);
        CHECK(cc_write_trace((dir + "/trace_b.csv").c_str(), 1.4, 0) == 0);
        CHECK(cc_write_trace((dir + "/trace_loop.csv").c_str(), 1.2, 1) == 0);
        two_instances(dir);
        reinit();
        tick_loop(dir);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "client_cpp: %s\n", e.what());
        return 1;
    }
    std::printf("client_cpp: %s\n", failures ? "FAILED" : "ok");
    return failures ? 1 : 0;
}
