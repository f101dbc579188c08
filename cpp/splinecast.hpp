// splinecast.hpp -- a small header-only C++ layer over the C API (C++17).
//
// RAII handles (move-only; destroyed in the right order by scope), errors
// as exceptions carrying the library's own message, and spans over the
// image planes.  Everything else is the C API: each handle gives its
// pointer with get(), so any C call stays one step away.
//
//   splinecast::context ctx;
//   auto vol = splinecast::volume(ctx, desc);
//   auto cam = splinecast::camera(ctx, camera_desc, vol);
//   auto img = splinecast::render(vol, cam);        // throws splinecast::error
//   double centre = img.tau()[img.width() * (img.height() / 2) + img.width() / 2];
//
// Threads: as the C API says; the usual host gives each thread its own
// context and session, sharing one store (docs/examples/host_threads.cpp).
#ifndef SPLINECAST_HPP
#define SPLINECAST_HPP

#include "splinecast.h"
#include "splinecast_session.h"
#include "splinecast_store.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace splinecast {

// A failed call: what() is the library's message, status() its code.
class error : public std::runtime_error {
public:
    error(sc_status status, const std::string &message)
        : std::runtime_error(message), status_(status) {}
    sc_status status() const noexcept { return status_; }

private:
    sc_status status_;
};

// A contiguous view of n values (std::span where C++20 has it).
template <class T> class span {
public:
    span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    T *data() const noexcept { return data_; }
    std::size_t size() const noexcept { return size_; }
    T &operator[](std::size_t i) const noexcept { return data_[i]; }
    T *begin() const noexcept { return data_; }
    T *end() const noexcept { return data_ + size_; }

private:
    T *data_;
    std::size_t size_;
};

namespace detail {
template <class T, void (*Destroy)(T *)> struct deleter {
    void operator()(T *p) const noexcept { Destroy(p); }
};
template <class T, void (*Destroy)(T *)> using handle = std::unique_ptr<T, deleter<T, Destroy>>;
} // namespace detail

// The root object: allocator and error record.  Owns nothing else; every
// object made from it must be destroyed first (declare it first).
class context {
public:
    explicit context(const sc_allocator *allocator = nullptr)
        : p_(sc_context_create(allocator)) {
        if (!p_)
            throw error(SC_OUT_OF_MEMORY, "splinecast: no memory for a context");
    }
    sc_context *get() const noexcept { return p_.get(); }
    // Throw the context's pending error when st is not SC_OK.
    void check(sc_status st) const {
        if (st == SC_OK)
            return;
        const char *msg = nullptr;
        sc_status rec = sc_context_error(p_.get(), &msg);
        throw error(st, rec != SC_OK && msg ? msg : sc_status_string(st));
    }

private:
    detail::handle<sc_context, sc_context_destroy> p_;
};

class volume {
public:
    volume(const context &ctx, const sc_volume_desc &desc) : ctx_(&ctx) {
        sc_volume *v = nullptr;
        ctx.check(sc_volume_create(ctx.get(), &desc, &v));
        p_.reset(v);
    }
    sc_volume *get() const noexcept { return p_.get(); }
    const context &ctx() const noexcept { return *ctx_; }

private:
    const context *ctx_;
    detail::handle<sc_volume, sc_volume_destroy> p_;
};

class camera {
public:
    camera(const context &ctx, const sc_camera_desc &desc, const volume &vol) {
        sc_camera *c = nullptr;
        ctx.check(sc_camera_create(ctx.get(), &desc, vol.get(), &c));
        p_.reset(c);
    }
    explicit camera(sc_camera *owned) noexcept : p_(owned) {}
    sc_camera *get() const noexcept { return p_.get(); }
    sc_camera_info info() const noexcept {
        sc_camera_info i;
        sc_camera_get_info(p_.get(), &i);
        return i;
    }

private:
    detail::handle<sc_camera, sc_camera_destroy> p_;
};

class image {
public:
    image(const context &ctx, std::int32_t width, std::int32_t height) {
        sc_image *i = nullptr;
        ctx.check(sc_image_create(ctx.get(), width, height, &i));
        p_.reset(i);
    }
    sc_image *get() const noexcept { return p_.get(); }
    std::int32_t width() const noexcept { return size().first; }
    std::int32_t height() const noexcept { return size().second; }
    std::size_t pixels() const noexcept {
        return static_cast<std::size_t>(width()) * static_cast<std::size_t>(height());
    }
    span<double> tau() const noexcept { return {sc_image_tau(p_.get()), pixels()}; }
    span<double> alpha() const noexcept { return {sc_image_alpha(p_.get()), pixels()}; }
    // Empty unless the image was rendered with shading.
    span<double> z() const noexcept { return plane(sc_image_z(p_.get()), 1); }
    span<double> normal() const noexcept { return plane(sc_image_normal(p_.get()), 3); }
    span<double> shade() const noexcept { return plane(sc_image_shade(p_.get()), 1); }

private:
    std::pair<std::int32_t, std::int32_t> size() const noexcept {
        std::int32_t w = 0, h = 0;
        sc_image_size(p_.get(), &w, &h);
        return {w, h};
    }
    span<double> plane(double *p, std::size_t k) const noexcept {
        return {p, p && sc_image_has_shading(p_.get()) ? k * pixels() : 0};
    }
    detail::handle<sc_image, sc_image_destroy> p_;
};

// Direct render; opts may be null (the defaults).
inline image render(const volume &vol, const camera &cam, const sc_render_opts *opts = nullptr) {
    sc_camera_info ci = cam.info();
    image img(vol.ctx(), ci.width, ci.height);
    vol.ctx().check(sc_render(vol.get(), cam.get(), opts, img.get()));
    return img;
}

inline void preprocess(const volume &vol, const camera &cam, const std::string &path,
                       const sc_preprocess_opts *opts = nullptr) {
    vol.ctx().check(sc_preprocess(vol.get(), cam.get(), path.c_str(), opts));
}

// An open weight store; sessions of other contexts (other threads) may
// share it, each reporting errors in its own context.
class store {
public:
    store(const context &ctx, const std::string &path, const sc_store_open_opts *opts = nullptr)
        : ctx_(&ctx) {
        sc_store *s = nullptr;
        ctx.check(sc_store_open(ctx.get(), path.c_str(), opts, &s));
        p_.reset(s);
    }
    sc_store *get() const noexcept { return p_.get(); }
    sc_store_info info() const noexcept {
        sc_store_info i;
        sc_store_get_info(p_.get(), &i);
        return i;
    }
    image render(const double *coeffs, int threads = 0) const {
        sc_store_info i = info();
        image img(*ctx_, i.camera.width, i.camera.height);
        ctx_->check(sc_store_render(p_.get(), coeffs, threads, img.get()));
        return img;
    }

private:
    const context *ctx_;
    detail::handle<sc_store, sc_store_close> p_;
};

class session {
public:
    // On a store, from the whole mesh's coefficients (copied).
    session(const context &ctx, const store &st, const double *coeffs,
            const sc_session_opts *opts = nullptr)
        : ctx_(&ctx) {
        sc_session *s = nullptr;
        ctx.check(sc_session_create(ctx.get(), st.get(), coeffs, opts, &s));
        p_.reset(s);
    }
    // Storeless: exact footprints at each edit.
    session(const context &ctx, const volume &vol, const camera &cam,
            const sc_session_opts *opts = nullptr)
        : ctx_(&ctx) {
        sc_session *s = nullptr;
        ctx.check(sc_session_create_storeless(ctx.get(), vol.get(), cam.get(), opts, &s));
        p_.reset(s);
    }
    sc_session *get() const noexcept { return p_.get(); }
    // One atomic batch; returns the dirty rectangle.
    sc_rect edit(const std::vector<sc_edit> &edits) {
        sc_rect dirty{};
        ctx_->check(sc_session_edit(p_.get(), edits.data(), edits.size(), &dirty));
        return dirty;
    }
    sc_rect brush(const sc_brush &b) {
        sc_rect dirty{};
        ctx_->check(sc_session_brush(p_.get(), &b, &dirty));
        return dirty;
    }
    image current(int view = 0) const {
        std::int32_t w = 0, h = 0;
        sc_session_view_size(p_.get(), view, &w, &h);
        image img(*ctx_, w, h);
        ctx_->check(sc_session_view_image(p_.get(), view, img.get()));
        return img;
    }

private:
    const context *ctx_;
    detail::handle<sc_session, sc_session_destroy> p_;
};

} // namespace splinecast

#endif
