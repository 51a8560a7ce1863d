// Reads .sh3d files with Sweet Home 3D's own reader and prints what it found, one JSON object per file.
//
// Run as a single-file source program, headless, with the sweethome3d jar on the class path:
//   java -Djava.awt.headless=true -cp sweethome3d.jar tests/java/ReadHome.java HOME.sh3d [HOME.sh3d...]
// The reader is HomeFileRecorder as the Sweet Home 3D 7 application builds it (Home.xml entry preferred),
// without user preferences. Every piece's model (and icon) content is opened and its bytes counted, so a
// model entry missing from the archive fails here, as it would in the application.
// Output, one line per file: {"version": ..., "levels": [...], "walls": n, "rooms": [...], "furniture": [...]},
// furniture flattened out of groups, each piece's plan x, y (cm), elevation (cm, above its level), angle
// (radians), width, depth, height (cm), its level's elevation, name, catalogId, model entry and bytes, its
// light sources (-1: not a light); for a file it cannot read, {"error": "..."} (and the exit status is 1).

import com.eteks.sweethome3d.io.HomeFileRecorder;
import com.eteks.sweethome3d.model.Content;
import com.eteks.sweethome3d.model.Home;
import com.eteks.sweethome3d.model.HomeDoorOrWindow;
import com.eteks.sweethome3d.model.HomeFurnitureGroup;
import com.eteks.sweethome3d.model.HomeLight;
import com.eteks.sweethome3d.model.HomePieceOfFurniture;
import com.eteks.sweethome3d.model.Level;
import com.eteks.sweethome3d.model.Room;
import com.eteks.sweethome3d.tools.URLContent;
import java.io.InputStream;
import java.util.ArrayList;
import java.util.List;

public class ReadHome {
  static String text(String s) {
    if (s == null) {
      return "null";
    }
    StringBuilder b = new StringBuilder("\"");
    for (char c : s.toCharArray()) {
      if (c == '"' || c == '\\') {
        b.append('\\').append(c);
      } else if (c < 0x20) {
        b.append(String.format("\\u%04x", (int) c));
      } else {
        b.append(c);
      }
    }
    return b.append('"').toString();
  }

  static long bytes(Content content) throws Exception {
    if (content == null) {
      return -1;
    }
    long n = 0;
    try (InputStream in = content.openStream()) {
      byte[] buffer = new byte[8192];
      for (int k; (k = in.read(buffer)) != -1; ) {
        n += k;
      }
    }
    return n;
  }

  static String where(Content content) {
    return content instanceof URLContent ? ((URLContent) content).getURL().toString() : String.valueOf(content);
  }

  static void leaves(List<HomePieceOfFurniture> pieces, List<HomePieceOfFurniture> out) {
    for (HomePieceOfFurniture p : pieces) {
      if (p instanceof HomeFurnitureGroup) {
        leaves(((HomeFurnitureGroup) p).getFurniture(), out);
      } else {
        out.add(p);
      }
    }
  }

  public static void main(String[] args) throws Exception {
    int failed = 0;
    for (String file : args) {
      try {
        System.out.println(describe(new HomeFileRecorder(0, false, null, false, true).readHome(file)));
      } catch (Exception ex) {
        failed++;
        Throwable cause = ex.getCause() != null ? ex.getCause() : ex;
        System.out.println("{\"error\": " + text(ex.getClass().getSimpleName() + ": " + ex.getMessage() + " ("
            + cause.getClass().getSimpleName() + ": " + cause.getMessage() + ")") + "}");
      }
    }
    System.exit(failed == 0 ? 0 : 1);
  }

  static String describe(Home home) throws Exception {
    StringBuilder o = new StringBuilder("{\"version\": " + home.getVersion());
    o.append(", \"levels\": [");
    String sep = "";
    for (Level l : home.getLevels()) {
      o.append(sep).append("{\"name\": ").append(text(l.getName())).append(", \"elevation\": ").append(l.getElevation())
          .append(", \"height\": ").append(l.getHeight()).append("}");
      sep = ", ";
    }
    o.append("], \"walls\": ").append(home.getWalls().size()).append(", \"rooms\": [");
    sep = "";
    for (Room r : home.getRooms()) {
      o.append(sep).append("{\"name\": ").append(text(r.getName())).append(", \"points\": ").append(r.getPoints().length)
          .append(", \"area\": ").append(r.getArea()).append(", \"level\": ")
          .append(r.getLevel() == null ? "null" : text(r.getLevel().getName())).append("}");
      sep = ", ";
    }
    o.append("], \"furniture\": [");
    List<HomePieceOfFurniture> all = new ArrayList<>();
    leaves(home.getFurniture(), all);
    sep = "";
    for (HomePieceOfFurniture p : all) {
      o.append(sep).append("{\"name\": ").append(text(p.getName()))
          .append(", \"catalogId\": ").append(text(p.getCatalogId()))
          .append(", \"x\": ").append(p.getX()).append(", \"y\": ").append(p.getY())
          .append(", \"elevation\": ").append(p.getElevation()).append(", \"angle\": ").append(p.getAngle())
          .append(", \"width\": ").append(p.getWidth()).append(", \"depth\": ").append(p.getDepth())
          .append(", \"height\": ").append(p.getHeight())
          .append(", \"levelElevation\": ").append(p.getLevel() == null ? 0 : p.getLevel().getElevation())
          .append(", \"mirrored\": ").append(p.isModelMirrored())
          .append(", \"visible\": ").append(p.isVisible())
          .append(", \"doorOrWindow\": ").append(p instanceof HomeDoorOrWindow)
          .append(", \"lightSources\": ").append(p instanceof HomeLight ? ((HomeLight) p).getLightSources().length : -1)
          .append(", \"model\": ").append(text(where(p.getModel())))
          .append(", \"modelBytes\": ").append(bytes(p.getModel()))
          .append(", \"iconBytes\": ").append(bytes(p.getIcon())).append("}");
      sep = ", ";
    }
    return o.append("]}").toString();
  }
}
