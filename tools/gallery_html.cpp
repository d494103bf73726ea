// `myxo gallery`, part 2: the page. Inline CSS (flex cards, one column under 700 px) and an inline
// script that records, into #media-check, whether every <video> loaded its metadata (duration)
// and every <img> its pixels: the browser test reads it from the DOM (docs/GALLERY.md).
#include <sstream>

#include "myxo/gallery.hpp"
#include "myxo/output.hpp"
#include "myxo/produce.hpp"

namespace myxo {

namespace {

const char* kCss = R"(
body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1400px;padding:1em;color:#222;background:#fafafa}
h1{font-size:1.6em}h2{border-bottom:2px solid #888;padding-bottom:.2em;margin-top:1.5em}
.cards{display:flex;flex-wrap:wrap;gap:1em}
.card{flex:1 1 420px;max-width:680px;background:#fff;border:1px solid #ccc;border-radius:6px;padding:.8em;box-sizing:border-box}
.card h3{margin:.1em 0 .4em;font-size:1.1em}
.meta{font-size:.9em;color:#444;margin:.2em 0}
video,img{display:block;max-width:100%;height:auto;margin:.4em 0;background:#000}
img.plot{background:#fff}
figure{margin:0}.pair{display:flex;gap:.6em}.pair figure{flex:1 1 0;min-width:0}figcaption{font-size:.85em;color:#555}
table{border-collapse:collapse;font-size:.85em}td,th{border:1px solid #ddd;padding:.15em .4em;text-align:left}
.pending li{margin:.2em 0}
#media-check{font-size:.9em;padding:.5em;border:1px solid #ccc;background:#fff}
@media (max-width:700px){body{padding:.4em}.pair{flex-direction:column}.card{flex-basis:100%;max-width:100%}table{font-size:.75em}}
)";

const char* kScript = R"(
(function(){
  var box=document.getElementById('media-check');
  var items=[].slice.call(document.querySelectorAll('video,img'));
  var pending=items.length, ok=0, failed=[];
  function show(){
    box.setAttribute('data-pending',String(pending));
    box.setAttribute('data-ok',String(ok));
    box.setAttribute('data-failed',String(failed.length));
    box.setAttribute('data-done',pending===0?'1':'0');
    var w=document.documentElement.scrollWidth, iw=window.innerWidth;  // phone width: no sideways scrolling
    box.setAttribute('data-overflow',w>iw+1?'1':'0');
    box.setAttribute('data-widths',w+'/'+iw);
    box.textContent='Media check: '+ok+' of '+items.length+' loaded, '+failed.length+' failed'+
      (pending?', '+pending+' pending':'')+(failed.length?': '+failed.join(', '):'');
  }
  function settle(el,good){
    if(el.getAttribute('data-load'))return;
    el.setAttribute('data-load',good?'ok':'error');
    if(el.tagName==='VIDEO')el.setAttribute('data-duration',String(el.duration));
    pending--; if(good)ok++; else failed.push(el.getAttribute('src'));
    show();
  }
  items.forEach(function(el){
    if(el.tagName==='VIDEO'){
      var v=function(){settle(el,isFinite(el.duration)&&el.duration>0);};
      el.addEventListener('loadedmetadata',v);
      el.addEventListener('error',function(){settle(el,false);});
      if(el.readyState>=1)v(); else if(el.error)settle(el,false);
    }else{
      var i=function(){settle(el,el.naturalWidth>0);};
      el.addEventListener('load',i);
      el.addEventListener('error',function(){settle(el,false);});
      if(el.complete)i();
    }
  });
  show();
})();
)";

std::string chapter_title(int c) {  // thesis Chapter 1, the outline of the thesis
  switch (c) {
    case 2: return "Chapter 2. Cell flexibility affects the alignment of model myxobacteria";
    case 3: return "Chapter 3. Restriction of lateral movement facilitates the alignment of model myxobacteria population";
    case 4: return "Chapter 4. Effect of reversal time on cell movement patterns in model myxobacteria populations";
    case 5: return "Chapter 5. Short-range guiding can result in the formation of circular aggregates";
    case 6: return "Chapter 6. Three-dimensional simulations of myxobacteria movement";
    default: return "Other scenarios";
  }
}

std::string thesis_ref(const GalleryEntry& e) {
  std::string s = e.section.empty() ? "" : "thesis Section " + e.section;
  if (!e.figure.empty()) s += (s.empty() ? "thesis " : ", ") + e.figure;
  return s.empty() ? "no thesis section" : s;
}

void card(std::ostringstream& o, const GalleryEntry& e) {
  using output::number;
  const std::string n = html_escape(e.name), t = html_escape(e.title);
  o << "<article class=\"card\" id=\"" << n << "\">\n<h3>" << t << "</h3>\n";
  o << "<p class=\"meta\">" << n << " &middot; " << html_escape(thesis_ref(e)) << "</p>\n";
  o << "<p class=\"meta\">" << html_escape(e.status) << ": " << number(e.simulated_min, 4) << " of "
    << number(e.duration_min, 4) << " simulated min in " << html_escape(human_duration(e.wall_s)) << " wall, "
    << e.steps << " steps, " << html_escape(e.integrator) << " atol " << number(e.atol_m, 3) << " m</p>\n";
  o << "<video controls preload=\"metadata\" width=\"640\" poster=\"" << n << "/poster.png\" src=\"" << n
    << "/movie.mp4\">" << t << "</video>\n";
  o << "<div class=\"pair\">\n<figure><img src=\"" << n << "/poster.png\" width=\"640\" alt=\"Poster of " << n
    << ": the last frame of the movie\"><figcaption>Poster: the last frame</figcaption></figure>\n";
  o << "<figure><img class=\"plot\" src=\"" << html_escape(e.plot) << "\" width=\"640\" alt=\"Analysis of " << n << ": "
    << html_escape(e.plot_measure) << "\"><figcaption>Analysis: " << html_escape(e.plot_measure)
    << "</figcaption></figure>\n</div>\n";
  o << "<details><summary>Parameters that differ from the defaults (" << e.changed.size()
    << ")</summary>\n<table><tr><th>key</th><th>value (user units)</th></tr>\n";
  for (const auto& [k, v] : e.changed)
    o << "<tr><td>" << html_escape(k) << "</td><td>" << html_escape(v) << "</td></tr>\n";
  o << "</table></details>\n</article>\n";
}

}  // namespace

std::string gallery_html(const std::vector<GalleryEntry>& entries) {
  std::ostringstream o;
  int produced = 0;
  for (const auto& e : entries) produced += e.produced;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>myxo: the thesis's supplementary movies</title>\n<style>" << kCss << "</style>\n</head>\n<body>\n"
    << "<h1>myxo: the thesis's supplementary movies</h1>\n<p>" << produced << " of " << entries.size()
    << " movies produced (<code>myxo produce</code>; table: <a href=\"produce.md\">produce.md</a>, "
    << "<a href=\"produce.csv\">produce.csv</a>).</p>\n<p id=\"media-check\">Media check: not run (needs "
       "JavaScript)</p>\n";
  int chapter = -1;
  auto close = [&] {
    if (chapter >= 0) o << "</div>\n</section>\n";
  };
  for (const auto& e : entries) {
    if (!e.produced) continue;
    if (e.chapter != chapter) {
      close();
      chapter = e.chapter;
      o << "<section>\n<h2>" << html_escape(chapter_title(chapter)) << "</h2>\n<div class=\"cards\">\n";
    }
    card(o, e);
  }
  close();
  if (produced < static_cast<int>(entries.size())) {
    o << "<section class=\"pending\">\n<h2>Not produced yet</h2>\n<ul>\n";
    for (const auto& e : entries) {
      if (e.produced) continue;
      o << "<li><b>" << html_escape(e.name) << "</b> (" << html_escape(thesis_ref(e)) << "): " << html_escape(e.title)
        << "; " << html_escape(e.status) << "; " << output::number(e.duration_min, 4)
        << " simulated min, estimated " << html_escape(human_duration(e.estimate_s)) << " wall</li>\n";
    }
    o << "</ul>\n</section>\n";
  }
  o << "<script>" << kScript << "</script>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace myxo
