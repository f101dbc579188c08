// host_threads.cpp -- a threaded C++ host on the installed splinecast
// (splinecast.hpp): one store opened once, then several threads, each with
// its own context and session on that store, editing at once; every
// thread's final image must equal the same edits run alone, and a
// library error must come back as an exception with its message.
#include <splinecast.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

namespace sc = splinecast;

static std::vector<sc_edit> edits_of(unsigned seed, int n, int count)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> at(0, n - 1);
    std::uniform_real_distribution<double> by(-5.0, 5.0);
    std::vector<sc_edit> e;
    for (int k = 0; k < count; k++)
        e.push_back(sc_edit{SC_EDIT_ADD, at(rng), at(rng), at(rng), by(rng)});
    return e;
}

// The session's image after applying `edits` one at a time.
static std::vector<double> run(const sc::store &st, const std::vector<double> &coeffs,
                               const std::vector<sc_edit> &edits)
{
    sc::context ctx; // this thread's own: its errors land here
    sc::session s(ctx, st, coeffs.data());
    for (const sc_edit &e : edits)
        s.edit({e});
    sc::image img = s.current();
    return std::vector<double>(img.tau().begin(), img.tau().end());
}

int main()
{
    const int N = 12, THREADS = 4;
    std::vector<double> coeffs(static_cast<std::size_t>(N) * N * N);
    for (std::size_t x = 0; x < coeffs.size(); x++)
        coeffs[x] = static_cast<double>(x % 97);
    try {
        sc::context main_ctx;
        sc_volume_desc vd;
        sc_volume_desc_init(&vd);
        vd.dims[0] = vd.dims[1] = vd.dims[2] = N;
        vd.coeffs = coeffs.data();
        sc::volume vol(main_ctx, vd);
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 48, 48);
        cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
        sc::camera cam(main_ctx, cd, vol);
        sc::preprocess(vol, cam, "host-threads.scs");
        sc_store_open_opts oo;
        sc_store_open_opts_init(&oo);
        sc::store st(main_ctx, "host-threads.scs", &oo);

        std::vector<std::vector<sc_edit>> work;
        for (int t = 0; t < THREADS; t++)
            work.push_back(edits_of(100u + static_cast<unsigned>(t), N, 300));
        std::vector<std::vector<double>> together(THREADS), alone(THREADS);
        std::vector<std::thread> threads;
        std::vector<std::string> failures(THREADS);
        for (int t = 0; t < THREADS; t++)
            threads.emplace_back([&, t] {
                try {
                    together[t] = run(st, coeffs, work[t]);
                } catch (const sc::error &e) {
                    failures[t] = e.what();
                }
            });
        for (std::thread &th : threads)
            th.join();
        for (int t = 0; t < THREADS; t++) {
            if (!failures[t].empty()) {
                std::fprintf(stderr, "host_threads: thread %d: %s\n", t, failures[t].c_str());
                return 1;
            }
            alone[t] = run(st, coeffs, work[t]);
            if (alone[t] != together[t]) {
                std::fprintf(stderr, "host_threads: thread %d differs from its serial run\n", t);
                return 1;
            }
        }
        // an error is an exception with the library's message
        try {
            sc::session bad(main_ctx, st, coeffs.data());
            bad.edit({sc_edit{SC_EDIT_SET, N, 0, 0, 1.0}});
            std::fprintf(stderr, "host_threads: an edit outside the mesh was accepted\n");
            return 1;
        } catch (const sc::error &e) {
            if (e.status() != SC_RANGE && e.status() != SC_INVALID_ARGUMENT) {
                std::fprintf(stderr, "host_threads: unexpected status %d: %s\n", e.status(),
                             e.what());
                return 1;
            }
            std::printf("refused as expected: %s\n", e.what());
        }
        std::printf("%d threads, one store, %zu edits each: equal to serial (kernels: %s)\n",
                    THREADS, work[0].size(), sc_cpu_path());
    } catch (const sc::error &e) {
        std::fprintf(stderr, "host_threads: %s\n", e.what());
        return 1;
    }
    std::remove("host-threads.scs");
    return 0;
}
