// A linked GLSL program. Compile and link failures throw aa::Unavailable with the driver's log,
// naming the stage (the sources are the library's own, so a rejection means a missing feature).
#pragma once

#include <string>

namespace aa::gl {

class Context;

struct ShaderSources {
    std::string vertex;
    std::string geometry; // optional
    std::string fragment;
};

class Program {
  public:
    // Attribute locations are bound by name order of `attributes` (0, 1, 2...), before linking.
    Program(Context& ctx, const ShaderSources& sources, const char* const* attributes = nullptr,
            int attribute_count = 0);
    ~Program();
    Program(const Program&) = delete;
    Program& operator=(const Program&) = delete;

    void use();
    int uniform(const char* name) const; // -1 when the program has no such active uniform
    // Sets a uniform of this program (it is made the current one); a name the program does not
    // use is ignored, as GL ignores location -1.
    void set(const char* name, int value);
    void set(const char* name, float value);
    unsigned id() const { return program_; }

  private:
    Context& ctx_;
    unsigned program_ = 0;
};

} // namespace aa::gl
