# The run configuration: every part's config struct (declared in the part's config.hpp) gathered into one
# rekep::Config, read from and written to YAML.
rekep_add_part(config
  SOURCES config.cpp
  DEPS Eigen3::Eigen yaml-cpp)
