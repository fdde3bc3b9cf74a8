// The module's one exported symbol; everything else lives in lvio_stereo_frontend so the tests can link it.
#include "stereo_plugin.hpp"

LVIO_EXPORT_PLUGIN(lvio::stereo::StereoPlugin, "stereo")
